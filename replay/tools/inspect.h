// `col-replay inspect CHECKPOINT`. It says what a replay checkpoint holds, for
// operators and for tests that count transitions end to end (tests/integration/
// netns_faults_test.sh): the buffers' sizes, the counters, the rejections by
// reason, and how many agent rows repeat another row of the same actor and
// episode (same observation and action: a transition stored twice). Free
// functions on a file: safe from any thread.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "idl/base/status.h"

namespace col::replay {

struct CheckpointSummary {
  std::string env;
  uint64_t expert_rows = 0;
  uint64_t agent_rows = 0;
  uint64_t inserts_total = 0;
  uint64_t agent_duplicate_rows = 0;
  std::map<std::string, uint64_t> rejected;
};

// Reads `path` (replay/checkpoint.h: NotFound, DataLoss) and summarizes it.
Result<CheckpointSummary> SummarizeCheckpoint(const std::string& path);

// One line of key=value pairs (rejected_REASON=N for each reason).
std::string FormatSummary(const CheckpointSummary& s);

}  // namespace col::replay
