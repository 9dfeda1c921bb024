// UniformSelector: one pool of expert + agent items, each drawn with equal
// probability, with replacement (DDPG and BC+DDPG). expert_only batches draw
// from the expert buffer alone. Not thread-safe: one owner (see interface.h).
#pragma once

#include "replay/selectors/interface.h"

namespace col::replay {

class UniformSelector final : public Selector {
 public:
  std::string_view name() const override { return "uniform"; }
  void Inserted(BufferKind, int64_t, uint64_t) override {}
  Status CheckReady(int batch_size, bool expert_only, const BufferSizes& sizes) const override;
  void Select(int batch_size, bool expert_only, const BufferSizes& sizes, Rng& rng,
              std::vector<Selection>* out) override;
};

}  // namespace col::replay
