#include "replay/checkpoint.h"

#include "idl/checkpoint_file.h"

namespace col::replay {

Status SaveCheckpoint(const ReplayTable& table, const std::string& path) {
  return WriteCheckpoint(table.ToCheckpoint(), path);
}

Status WriteCheckpoint(const ReplayCheckpoint& checkpoint, const std::string& path) {
  std::string payload;
  if (!checkpoint.SerializeToString(&payload)) {
    return Internal("replay checkpoint " + path + ": serializing the payload failed (over 2 GiB?)");
  }
  return WriteCheckpointFile(path, kReplayCheckpointFormat, payload);
}

Result<ReplayCheckpoint> ReadCheckpoint(const std::string& path) {
  COL_ASSIGN_OR_RETURN(std::string payload, ReadCheckpointFile(path, kReplayCheckpointFormat));
  ReplayCheckpoint checkpoint;
  if (!checkpoint.ParseFromString(payload)) {
    return DataLoss("replay checkpoint " + path + ": payload is not a ReplayCheckpoint");
  }
  return checkpoint;
}

Status RestoreCheckpoint(const std::string& path, ReplayTable* table) {
  COL_ASSIGN_OR_RETURN(ReplayCheckpoint checkpoint, ReadCheckpoint(path));
  Status st = table->Restore(checkpoint);
  return st.ok() ? st : st.WithContext("replay checkpoint " + path);
}

}  // namespace col::replay
