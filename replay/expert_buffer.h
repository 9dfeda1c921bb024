// ExpertBuffer: the permanent store of demonstrations (and human interventions)
// that CoL mixes into every batch; it only grows, never evicts. Not
// thread-safe: one owner (a ReplayTable, inside its lock).
#pragma once

#include <cstdint>
#include <optional>

#include "replay/storage.h"

namespace col::replay {

class ExpertBuffer {
 public:
  ExpertBuffer(int obs_dim, int action_dim) : storage_(obs_dim, action_dim) {}

  int64_t size() const { return size_; }

  // Appends every row of `src` with ids first_id, first_id + 1, ... (or
  // src.item_ids). Returns the slot of the first row; slots are consecutive.
  // REQUIRES: ids ascend past every stored id.
  int64_t Append(const RowSource& src, uint64_t first_id);

  // Slot of the item with this id, or nullopt.
  std::optional<int64_t> Find(uint64_t item_id) const;

  const TransitionStorage& storage() const { return storage_; }

 private:
  TransitionStorage storage_;
  int64_t size_ = 0;  // rows in use; storage_ may hold more (amortised growth)
};

}  // namespace col::replay
