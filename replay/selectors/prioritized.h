// PrioritizedSelector: proportional prioritized replay (Schaul et al. 2016)
// over one pool of expert + agent items, as in CoL+PER: P(i) = p_i^alpha /
// sum_k p_k^alpha with p_i = priority + epsilon (+ expert_bonus for expert
// items); new items get the largest priority seen so far; importance weights
// w_i = (N P(i))^-beta divided by the batch's largest weight. Draws are
// stratified: the mass is cut into batch_size equal segments, one draw in each.
// Not thread-safe: one owner (see interface.h).
#pragma once

#include <cstdint>
#include <vector>

#include "replay/selectors/interface.h"
#include "replay/sum_tree.h"

namespace col::replay {

struct PrioritizedConfig {
  // Priority exponent (CoL+PER code: 0.3; 0 is uniform).
  double alpha = 0.3;
  // Importance-weight exponent at the first batch (CoL+PER code: 1.0).
  double beta = 1.0;
  // Exponent reached after beta_anneal_batches batches, linearly from beta.
  double beta_final = 1.0;
  // Batches over which beta moves to beta_final; 0 keeps beta constant.
  uint64_t beta_anneal_batches = 0;
  // Added to every priority so no item gets probability 0.
  double epsilon = 1e-6;
  // Extra priority for expert items (DDPGfD's epsilon_D); 0 = none.
  double expert_bonus = 0.0;
  // Priority of the first inserted items, before any update.
  double initial_priority = 1.0;
};

class PrioritizedSelector final : public Selector {
 public:
  explicit PrioritizedSelector(const PrioritizedConfig& config);

  std::string_view name() const override { return "prioritized"; }
  void Inserted(BufferKind buffer, int64_t slot, uint64_t item_id) override;
  Status CheckReady(int batch_size, bool expert_only, const BufferSizes& sizes) const override;
  void Select(int batch_size, bool expert_only, const BufferSizes& sizes, Rng& rng,
              std::vector<Selection>* out) override;
  void UpdatePriority(BufferKind buffer, int64_t slot, float priority) override;
  void SaveState(const std::vector<ItemRef>& items, PrioritySelectorState* state) const override;
  void RestoreState(const std::vector<ItemRef>& items, const PrioritySelectorState& state) override;

  // The beta the next batch uses.
  double CurrentBeta() const;
  // p_i (epsilon and bonus included) of a stored item.
  double Priority(BufferKind buffer, int64_t slot) const;
  // Largest p_i seen, which new items get.
  double max_priority() const { return max_priority_; }

 private:
  void SetPriority(BufferKind buffer, int64_t slot, double priority);

  const PrioritizedConfig config_;
  SumTree expert_tree_;                 // p_i^alpha per expert slot
  SumTree agent_tree_;                  // p_i^alpha per agent slot
  std::vector<float> expert_priority_;  // p_i per expert slot, for checkpoints
  std::vector<float> agent_priority_;   // p_i per agent slot
  double max_priority_;
  double max_leaf_;  // max_priority_^alpha
  uint64_t batches_drawn_ = 0;
  std::vector<double> masses_;  // per-batch scratch
  std::vector<int64_t> slots_;  // per-batch scratch
};

}  // namespace col::replay
