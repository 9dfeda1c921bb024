// AgentBuffer: the FIFO ring of the actors' experience; when full, each new
// row evicts the oldest. Item ids stay valid across eviction: Find says when an
// id is no longer stored. Not thread-safe: one owner (a ReplayTable, inside its
// lock).
#pragma once

#include <cstdint>
#include <optional>

#include "replay/storage.h"

namespace col::replay {

class AgentBuffer {
 public:
  // REQUIRES: capacity > 0. Memory grows with use up to capacity rows.
  AgentBuffer(int obs_dim, int action_dim, int64_t capacity);

  int64_t size() const { return size_; }
  int64_t capacity() const { return capacity_; }
  // Rows evicted since construction.
  uint64_t evicted() const { return evicted_; }

  // What an Append wrote: rows [skipped, num_rows) of the source went to slots
  // first_slot, first_slot + 1, ... (mod capacity). skipped > 0 only when one
  // source holds more rows than the capacity.
  struct Appended {
    int64_t first_slot = 0;
    int64_t skipped = 0;
  };
  // Appends every row of `src` with ids first_id + row (or src.item_ids),
  // evicting the oldest rows when full. REQUIRES: ids ascend past every stored id.
  Appended Append(const RowSource& src, uint64_t first_id);

  // Makes the next Append start at slot `head` (checkpoint restore keeps the
  // ring's layout). REQUIRES: size() == 0, 0 <= head < capacity().
  void StartAt(int64_t head);
  int64_t head() const { return head_; }

  // Slot of the i-th stored row, 0 = oldest. REQUIRES: 0 <= i < size().
  int64_t SlotAt(int64_t i) const { return (head_ + i) % capacity_; }

  // Slot of the item with this id, or nullopt when it was evicted or never stored.
  std::optional<int64_t> Find(uint64_t item_id) const;

  const TransitionStorage& storage() const { return storage_; }

 private:
  TransitionStorage storage_;
  const int64_t capacity_;
  int64_t head_ = 0;  // slot of the oldest row
  int64_t size_ = 0;
  uint64_t evicted_ = 0;
};

}  // namespace col::replay
