// QueueSelector: on-policy use. Every agent item is handed out exactly once, in
// insertion order; a batch waits until batch_size unsampled items exist. Items
// the FIFO ring evicts before they are sampled are dropped and counted.
// expert_only batches draw uniformly from the expert buffer (pre-training).
// SaveState records the pending items, so a restored queue serves the items not
// yet handed out again, in the same order.
// Not thread-safe: one owner (see interface.h).
#pragma once

#include <deque>

#include "replay/selectors/interface.h"

namespace col::replay {

class QueueSelector final : public Selector {
 public:
  std::string_view name() const override { return "queue"; }
  void Inserted(BufferKind buffer, int64_t slot, uint64_t item_id) override;
  Status CheckReady(int batch_size, bool expert_only, const BufferSizes& sizes) const override;
  void Select(int batch_size, bool expert_only, const BufferSizes& sizes, Rng& rng,
              std::vector<Selection>* out) override;
  void SaveState(const std::vector<ItemRef>& items, PrioritySelectorState* state) const override;
  // Keeps pending exactly the restored agent items the checkpoint lists as
  // pending (a checkpoint of another selector lists none).
  void RestoreState(const std::vector<ItemRef>& items, const PrioritySelectorState& state) override;

  // Agent items waiting to be sampled.
  int64_t pending() const { return static_cast<int64_t>(pending_.size()); }
  // Agent items evicted before they were sampled.
  uint64_t dropped() const { return dropped_; }

 private:
  struct Pending {
    int64_t slot;
    uint64_t item_id;
  };
  std::deque<Pending> pending_;  // oldest first
  uint64_t dropped_ = 0;
};

}  // namespace col::replay
