#include "replay/selectors/fixed_ratio.h"

#include <cmath>
#include <string>

namespace col::replay {

namespace {

// Appends `count` uniform draws over [0, size) of `buffer`.
void DrawUniform(BufferKind buffer, int64_t size, int count, Rng& rng,
                 std::vector<Selection>* out) {
  const float p = 1.0f / static_cast<float>(size);
  for (int i = 0; i < count; ++i) out->push_back({buffer, UniformIndex(rng, size), p, 1.0f});
}

}  // namespace

FixedRatioSelector::FixedRatioSelector(const FixedRatioConfig& config) : config_(config) {
  COL_CHECK(config.expert_fraction >= 0.0 && config.expert_fraction <= 1.0);
}

int FixedRatioSelector::ExpertCount(int n) const {
  return static_cast<int>(std::lround(config_.expert_fraction * n));
}

Status FixedRatioSelector::CheckReady(int batch_size, bool expert_only,
                                      const BufferSizes& sizes) const {
  const int n_expert = expert_only ? batch_size : ExpertCount(batch_size);
  const int n_agent = batch_size - n_expert;
  if (n_expert > 0 && sizes.expert == 0) {
    return FailedPrecondition("fixed_ratio: expert buffer is empty, the batch needs " +
                              std::to_string(n_expert) + " expert items");
  }
  if (n_agent > 0 && sizes.agent == 0) {
    return FailedPrecondition("fixed_ratio: agent buffer is empty, the batch needs " +
                              std::to_string(n_agent) + " agent items");
  }
  return Status::Ok();
}

void FixedRatioSelector::Select(int batch_size, bool expert_only, const BufferSizes& sizes,
                                Rng& rng, std::vector<Selection>* out) {
  const int n_expert = expert_only ? batch_size : ExpertCount(batch_size);
  out->clear();
  out->reserve(static_cast<size_t>(batch_size));
  if (n_expert > 0) DrawUniform(BUFFER_EXPERT, sizes.expert, n_expert, rng, out);
  if (batch_size > n_expert)
    DrawUniform(BUFFER_AGENT, sizes.agent, batch_size - n_expert, rng, out);
}

}  // namespace col::replay
