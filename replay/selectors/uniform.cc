#include "replay/selectors/uniform.h"

namespace col::replay {

Status UniformSelector::CheckReady(int batch_size, bool expert_only,
                                   const BufferSizes& sizes) const {
  (void)batch_size;
  const int64_t pool = expert_only ? sizes.expert : sizes.expert + sizes.agent;
  if (pool == 0) {
    return FailedPrecondition(expert_only ? "uniform: expert buffer is empty"
                                          : "uniform: replay is empty");
  }
  return Status::Ok();
}

void UniformSelector::Select(int batch_size, bool expert_only, const BufferSizes& sizes, Rng& rng,
                             std::vector<Selection>* out) {
  const int64_t pool = expert_only ? sizes.expert : sizes.expert + sizes.agent;
  const float p = 1.0f / static_cast<float>(pool);
  out->resize(static_cast<size_t>(batch_size));
  for (auto& s : *out) {
    const int64_t i = UniformIndex(rng, pool);
    // The pool is expert slots [0, E) followed by agent slots [0, A).
    s = i < sizes.expert ? Selection{BUFFER_EXPERT, i, p, 1.0f}
                         : Selection{BUFFER_AGENT, i - sizes.expert, p, 1.0f};
  }
}

}  // namespace col::replay
