// Replay checkpoints: the whole ReplayTable (both buffers, selector state,
// counters, RNG) in one file, a CheckpointEnvelope{format "col.replay.v1",
// FNV-1a 64 checksum} around a ReplayCheckpoint. Files are written to a
// temporary name, fsynced and renamed (idl/checkpoint_file.h), so a crash never
// leaves a half-written checkpoint under the real name. Free functions: safe
// for concurrent use on distinct paths (the table itself is safe for
// concurrent use).
#pragma once

#include <string>

#include "idl/base/status.h"
#include "replay/table.h"

namespace col::replay {

inline constexpr char kReplayCheckpointFormat[] = "col.replay.v1";

// Writes `table`'s state to `path` (via path + ".tmp" and rename). Unavailable
// names the failing system call.
Status SaveCheckpoint(const ReplayTable& table, const std::string& path);
// Writes `checkpoint` (ReplayTable::ToCheckpoint's) to `path`, as SaveCheckpoint.
Status WriteCheckpoint(const ReplayCheckpoint& checkpoint, const std::string& path);

// Reads and checks a checkpoint file: NotFound, DataLoss for a truncated or
// corrupt file (bad envelope, format or checksum).
Result<ReplayCheckpoint> ReadCheckpoint(const std::string& path);

// ReadCheckpoint, then table->Restore (FailedPrecondition on an env mismatch).
// On error the table is unchanged.
Status RestoreCheckpoint(const std::string& path, ReplayTable* table);

}  // namespace col::replay
