// libFuzzer target: the replay checkpoint (replay/checkpoint.h
// RestoreCheckpoint into a ReplayTable for LunarLanderContinuous), as col-replay
// and col-train resume. Input: fuzz_util.h CheckpointInput (byte 0 even: the
// whole file; odd: the ReplayCheckpoint payload in a correct envelope); byte 0
// / 2 also picks the table's selector. A restored table must sample, take
// priority updates and checkpoint again.
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "replay/checkpoint.h"
#include "replay/synthetic.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  col::fuzz::QuietLogging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kSelectors[] = {"fixed_ratio", "uniform", "prioritized"};
  col::replay::ReplayTableConfig config;
  config.agent_capacity = 1000;
  config.selector.name = kSelectors[(data[0] / 2) % 3];
  config.rate_limiter = col::replay::RateLimiterConfig::MinSize(1);
  auto table = col::replay::ReplayTable::Create(col::replay::LanderSpec(), config);
  if (!table.ok()) std::abort();

  static col::fuzz::FuzzFile file("replay.ckpt");
  const std::string& path =
      file.Write(col::fuzz::CheckpointInput(col::replay::kReplayCheckpointFormat, data, size));
  if (!col::replay::RestoreCheckpoint(path, table->get()).ok()) return 0;

  for (bool expert_only : {false, true}) {
    auto batch = (*table)->Sample(32, expert_only, std::chrono::milliseconds(0));
    if (!batch.ok()) continue;
    std::vector<float> priorities(batch->item_id.size(), 0.5f);
    (void)(*table)->UpdatePriorities(batch->item_id, priorities);
  }
  (void)(*table)->ToCheckpoint().ByteSizeLong();
  return 0;
}
