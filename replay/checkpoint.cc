#include "replay/checkpoint.h"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace col::replay {

uint64_t Fnv1a64(std::string_view data) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

Status SaveCheckpoint(const ReplayTable& table, const std::string& path) {
  CheckpointEnvelope envelope;
  envelope.set_format(kReplayCheckpointFormat);
  if (!table.ToCheckpoint().SerializeToString(envelope.mutable_payload())) {
    return Internal("replay checkpoint: serializing the payload failed (over 2 GiB?)");
  }
  envelope.set_checksum(Fnv1a64(envelope.payload()));
  envelope.set_created_time(
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  std::string bytes;
  if (!envelope.SerializeToString(&bytes)) return Internal("replay checkpoint: serializing failed");
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    return Internal("replay checkpoint: cannot open " + tmp + ": " + std::strerror(errno));
  }
  // fsync before the rename, so the new name never points at unwritten data.
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                       std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int write_errno = errno;
  if (std::fclose(f) != 0 || !written) {
    std::remove(tmp.c_str());
    return Internal("replay checkpoint: writing " + tmp + " failed: " +
                    std::strerror(written ? errno : write_errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return Internal("replay checkpoint: rename " + tmp + " -> " + path + " failed: " +
                    std::strerror(errno));
  }
  return Status::Ok();
}

Result<ReplayCheckpoint> ReadCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("replay checkpoint " + path + ": " + std::strerror(errno));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  CheckpointEnvelope envelope;
  if (!envelope.ParseFromString(bytes.str())) {
    return DataLoss("replay checkpoint " + path + ": not a checkpoint envelope (truncated or corrupt)");
  }
  if (envelope.format() != kReplayCheckpointFormat) {
    return DataLoss("replay checkpoint " + path + ": format '" + envelope.format() +
                    "', expected '" + kReplayCheckpointFormat + "'");
  }
  if (Fnv1a64(envelope.payload()) != envelope.checksum()) {
    return DataLoss("replay checkpoint " + path + ": checksum mismatch (truncated or corrupt)");
  }
  ReplayCheckpoint checkpoint;
  if (!checkpoint.ParseFromString(envelope.payload())) {
    return DataLoss("replay checkpoint " + path + ": payload does not parse");
  }
  return checkpoint;
}

Status RestoreCheckpoint(const std::string& path, ReplayTable* table) {
  COL_ASSIGN_OR_RETURN(ReplayCheckpoint checkpoint, ReadCheckpoint(path));
  Status st = table->Restore(checkpoint);
  return st.ok() ? st : st.WithContext("replay checkpoint " + path);
}

}  // namespace col::replay
