#include "idl/checkpoint_file.h"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "idl/base/clock.h"
#include "idl/proto/checkpoint.pb.h"

namespace col {

uint64_t Fnv1a64(std::string_view data) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

Status WriteCheckpointFile(const std::string& path, const std::string& format,
                           const std::string& payload) {
  CheckpointEnvelope envelope;
  envelope.set_format(format);
  envelope.set_payload(payload);
  envelope.set_checksum(Fnv1a64(payload));
  envelope.set_created_time(UnixSeconds());
  std::string bytes;
  if (!envelope.SerializeToString(&bytes)) {
    return Internal("checkpoint " + path + ": serializing failed (over 2 GiB?)");
  }
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr)
    return Unavailable("checkpoint: cannot open " + tmp + ": " + std::strerror(errno));
  // fsync before the rename, so the real name never points at unwritten data.
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                       std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int write_errno = errno;
  if (std::fclose(f) != 0 || !written) {
    std::remove(tmp.c_str());
    return Unavailable("checkpoint: writing " + tmp +
                       " failed: " + std::strerror(written ? errno : write_errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return Unavailable("checkpoint: rename " + tmp + " -> " + path +
                       " failed: " + std::strerror(errno));
  }
  return Status::Ok();
}

Result<std::string> ReadCheckpointFile(const std::string& path, const std::string& format) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("checkpoint " + path + ": " + std::strerror(errno));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  CheckpointEnvelope envelope;
  if (!envelope.ParseFromString(bytes.str())) {
    return DataLoss("checkpoint " + path + ": not a checkpoint envelope (truncated or corrupt)");
  }
  if (envelope.format() != format) {
    return DataLoss("checkpoint " + path + ": format '" + envelope.format() + "', expected '" +
                    format + "'");
  }
  if (Fnv1a64(envelope.payload()) != envelope.checksum()) {
    return DataLoss("checkpoint " + path + ": checksum mismatch (truncated or corrupt)");
  }
  return std::move(*envelope.mutable_payload());
}

}  // namespace col
