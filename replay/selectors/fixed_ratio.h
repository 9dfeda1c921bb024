// FixedRatioSelector: CoL's sampler. Every batch holds exactly
// round(expert_fraction x N) expert items and the rest agent items, each drawn
// uniformly with replacement within its buffer; expert_only batches are all
// expert (pre-training). Not thread-safe: one owner (see interface.h).
#pragma once

#include "replay/selectors/interface.h"

namespace col::replay {

struct FixedRatioConfig {
  // Fraction of every training batch drawn from the expert buffer (paper: 0.25,
  // i.e. 128 of 512). 0 gives agent-only batches, 1 expert-only ones.
  double expert_fraction = 0.25;
};

class FixedRatioSelector final : public Selector {
 public:
  explicit FixedRatioSelector(const FixedRatioConfig& config);

  std::string_view name() const override { return "fixed_ratio"; }
  void Inserted(BufferKind, int64_t, uint64_t) override {}
  Status CheckReady(int batch_size, bool expert_only, const BufferSizes& sizes) const override;
  void Select(int batch_size, bool expert_only, const BufferSizes& sizes, Rng& rng,
              std::vector<Selection>* out) override;

  // Expert rows in a training batch of n.
  int ExpertCount(int n) const;

 private:
  const FixedRatioConfig config_;
};

}  // namespace col::replay
