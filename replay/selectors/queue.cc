#include "replay/selectors/queue.h"

#include <algorithm>
#include <string>

namespace col::replay {

void QueueSelector::Inserted(BufferKind buffer, int64_t slot, uint64_t item_id) {
  if (buffer != BUFFER_AGENT) return;
  // The ring overwrites its oldest item; if that one is still pending it is the
  // front of the queue (pending items are the newest stored ones).
  if (!pending_.empty() && pending_.front().slot == slot) {
    pending_.pop_front();
    ++dropped_;
  }
  pending_.push_back({slot, item_id});
}

Status QueueSelector::CheckReady(int batch_size, bool expert_only, const BufferSizes& sizes) const {
  if (expert_only) {
    if (sizes.expert == 0) return FailedPrecondition("queue: expert buffer is empty");
    return Status::Ok();
  }
  if (pending() < batch_size) {
    return FailedPrecondition("queue: " + std::to_string(pending()) +
                              " unsampled agent items, the batch needs " +
                              std::to_string(batch_size));
  }
  return Status::Ok();
}

void QueueSelector::Select(int batch_size, bool expert_only, const BufferSizes& sizes, Rng& rng,
                           std::vector<Selection>* out) {
  out->resize(static_cast<size_t>(batch_size));
  if (expert_only) {
    const float p = 1.0f / static_cast<float>(sizes.expert);
    for (auto& s : *out) s = {BUFFER_EXPERT, UniformIndex(rng, sizes.expert), p, 1.0f};
    return;
  }
  for (auto& s : *out) {
    s = {BUFFER_AGENT, pending_.front().slot, 1.0f, 1.0f};
    pending_.pop_front();
  }
}

void QueueSelector::SaveState(const std::vector<ItemRef>& items,
                              PrioritySelectorState* state) const {
  (void)items;
  state->Clear();
  state->mutable_queue_pending_item_id()->Reserve(static_cast<int>(pending_.size()));
  for (const Pending& p : pending_) state->add_queue_pending_item_id(p.item_id);
  state->set_queue_dropped(dropped_);
}

void QueueSelector::RestoreState(const std::vector<ItemRef>& items,
                                 const PrioritySelectorState& state) {
  // Pending ids are ascending (insertion order), so membership is a binary search.
  const auto& ids = state.queue_pending_item_id();
  pending_.clear();
  for (const ItemRef& item : items) {
    if (item.buffer == BUFFER_AGENT && std::binary_search(ids.begin(), ids.end(), item.item_id)) {
      pending_.push_back({item.slot, item.item_id});
    }
  }
  dropped_ = state.queue_dropped();
}

}  // namespace col::replay
