// Checkpoint files: one CheckpointEnvelope (idl/proto/checkpoint.proto) holding a
// format name, an FNV-1a 64 checksum and the payload. Written to a temporary
// name and renamed, so a crash never leaves a half-written file under the real
// name. Free functions: safe for concurrent use on distinct paths.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "idl/base/status.h"

namespace col {

// FNV-1a 64 of `data`.
uint64_t Fnv1a64(std::string_view data);

// Writes `payload` under `format` to `path` (via path + ".tmp", fsync, rename).
Status WriteCheckpointFile(const std::string& path, const std::string& format,
                           const std::string& payload);

// Reads `path` and returns the payload. NotFound when missing; DataLoss when the
// file is truncated or corrupt, its checksum does not match, or its format is not
// `format` (the message names the file and what was wrong).
Result<std::string> ReadCheckpointFile(const std::string& path, const std::string& format);

}  // namespace col
