#include "replay/expert_buffer.h"

#include <algorithm>

namespace col::replay {

int64_t ExpertBuffer::Append(const RowSource& src, uint64_t first_id) {
  const int64_t slot = size_;
  const int64_t needed = size_ + src.num_rows;
  if (needed > storage_.rows()) storage_.Resize(std::max<int64_t>(needed, 2 * storage_.rows()));
  storage_.Write(slot, src, 0, src.num_rows, first_id);
  size_ = needed;
  return slot;
}

std::optional<int64_t> ExpertBuffer::Find(uint64_t item_id) const {
  // Ids ascend with the slot, so a binary search finds them.
  int64_t lo = 0, hi = size_;
  while (lo < hi) {
    const int64_t mid = lo + (hi - lo) / 2;
    if (storage_.item_id(mid) < item_id) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  if (lo < size_ && storage_.item_id(lo) == item_id) return lo;
  return std::nullopt;
}

}  // namespace col::replay
