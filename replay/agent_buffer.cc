#include "replay/agent_buffer.h"

#include <algorithm>

namespace col::replay {

AgentBuffer::AgentBuffer(int obs_dim, int action_dim, int64_t capacity)
    : storage_(obs_dim, action_dim), capacity_(capacity) {
  COL_CHECK(capacity > 0);
}

AgentBuffer::Appended AgentBuffer::Append(const RowSource& src, uint64_t first_id) {
  Appended out;
  out.skipped = std::max<int64_t>(0, src.num_rows - capacity_);
  const int64_t count = src.num_rows - out.skipped;
  const int64_t needed = std::min(capacity_, size_ + count);
  if (needed > storage_.rows()) {
    storage_.Resize(std::min(capacity_, std::max<int64_t>(needed, 2 * storage_.rows())));
  }
  const uint64_t id = first_id + static_cast<uint64_t>(out.skipped);
  const int64_t evict = std::max<int64_t>(0, size_ + count - capacity_);
  evicted_ += static_cast<uint64_t>(evict + out.skipped);
  head_ = (head_ + evict) % capacity_;
  size_ -= evict;
  out.first_slot = (head_ + size_) % capacity_;
  // At most two contiguous runs: up to the end of the ring, then from slot 0.
  const int64_t run1 = std::min(count, capacity_ - out.first_slot);
  storage_.Write(out.first_slot, src, out.skipped, run1, id);
  if (run1 < count) {
    storage_.Write(0, src, out.skipped + run1, count - run1, id + static_cast<uint64_t>(run1));
  }
  size_ += count;
  return out;
}

void AgentBuffer::StartAt(int64_t head) {
  COL_CHECK(size_ == 0 && head >= 0 && head < capacity_);
  head_ = head;
  // Rows before the head are written only after a wrap: allocate the whole ring.
  if (head > 0) storage_.Resize(capacity_);
}

std::optional<int64_t> AgentBuffer::Find(uint64_t item_id) const {
  if (size_ == 0) return std::nullopt;
  // Without demonstrations inserted in between, ids are consecutive in ring
  // order: try the direct position first.
  const uint64_t oldest = storage_.item_id(head_);
  if (item_id >= oldest && item_id - oldest < static_cast<uint64_t>(size_)) {
    const int64_t slot = SlotAt(static_cast<int64_t>(item_id - oldest));
    if (storage_.item_id(slot) == item_id) return slot;
  }
  // Ids ascend from the oldest row to the newest: binary search in ring order.
  int64_t lo = 0, hi = size_;
  while (lo < hi) {
    const int64_t mid = lo + (hi - lo) / 2;
    if (storage_.item_id(SlotAt(mid)) < item_id) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  if (lo < size_ && storage_.item_id(SlotAt(lo)) == item_id) return SlotAt(lo);
  return std::nullopt;
}

}  // namespace col::replay
