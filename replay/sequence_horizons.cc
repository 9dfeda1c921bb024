#include "replay/sequence_horizons.h"

#include <algorithm>

#include "idl/base/status.h"

namespace col::replay {

SequenceHorizons::SequenceHorizons(const SequenceHorizonsConfig& config) : config_(config) {
  COL_CHECK(config.max_streams > 0 && config.max_above > 0);
}

SequenceHorizons::Stream& SequenceHorizons::Get(const Key& key) {
  auto it = streams_.find(key);
  if (it == streams_.end()) {
    if (static_cast<int>(streams_.size()) >= config_.max_streams) {
      streams_.erase(std::min_element(
          streams_.begin(), streams_.end(),
          [](const auto& a, const auto& b) { return a.second.last_use < b.second.last_use; }));
    }
    it = streams_.emplace(key, Stream{}).first;
  }
  it->second.last_use = ++tick_;
  return it->second;
}

uint64_t SequenceHorizons::Taken(uint32_t actor, uint64_t incarnation, uint64_t sequence) {
  Stream& s = Get({actor, incarnation});
  const uint64_t skipped = sequence > s.end ? sequence - s.end : 0;
  s.end = std::max(s.end, sequence + 1);
  if (sequence < s.next) return skipped;  // taken again (a resend)
  if (sequence > s.next) {
    s.above.insert(sequence);
    if (static_cast<int>(s.above.size()) <= config_.max_above) return skipped;
    // Too long a gap: give it up, the horizon moves to the lowest taken above it.
    given_up_ += *s.above.begin() - s.next;
    s.next = *s.above.begin();
  } else {
    s.next = sequence + 1;
  }
  while (!s.above.empty() && *s.above.begin() <= s.next) {
    if (*s.above.begin() == s.next) ++s.next;
    s.above.erase(s.above.begin());
  }
  return skipped;
}

void SequenceHorizons::Save(google::protobuf::RepeatedPtrField<ChunkStreamHorizon>* out) const {
  out->Clear();
  std::vector<std::pair<uint64_t, const std::pair<const Key, Stream>*>> order;
  order.reserve(streams_.size());
  for (const auto& entry : streams_) order.emplace_back(entry.second.last_use, &entry);
  std::sort(order.begin(), order.end());
  for (const auto& [use, entry] : order) {
    ChunkStreamHorizon* h = out->Add();
    h->set_actor_id(entry->first.first);
    h->set_incarnation(entry->first.second);
    h->set_next_sequence(entry->second.next);
  }
}

void SequenceHorizons::Restore(const google::protobuf::RepeatedPtrField<ChunkStreamHorizon>& in) {
  streams_.clear();
  tick_ = 0;
  const int first = std::max(0, in.size() - config_.max_streams);
  for (int i = first; i < in.size(); ++i) {
    const ChunkStreamHorizon& h = in.Get(i);
    Stream& s = streams_[{h.actor_id(), h.incarnation()}];
    s = Stream{};
    s.next = s.end = s.durable = h.next_sequence();
    s.last_use = ++tick_;
  }
}

void SequenceHorizons::MarkDurable(
    const google::protobuf::RepeatedPtrField<ChunkStreamHorizon>& saved) {
  for (const ChunkStreamHorizon& h : saved) {
    auto it = streams_.find({h.actor_id(), h.incarnation()});
    if (it != streams_.end()) it->second.durable = std::max(it->second.durable, h.next_sequence());
  }
}

std::vector<StreamHorizon> SequenceHorizons::Newest() const {
  std::map<uint32_t, std::pair<uint64_t, StreamHorizon>> newest;  // actor -> (last_use, horizon)
  for (const auto& [key, s] : streams_) {
    auto& slot = newest[key.first];
    if (slot.first > s.last_use) continue;
    slot = {s.last_use, StreamHorizon{.actor_id = key.first,
                                      .incarnation = key.second,
                                      .received = s.next,
                                      .after_gap = s.above.empty() ? 0 : *s.above.begin(),
                                      .durable = s.durable}};
  }
  std::vector<StreamHorizon> out;
  out.reserve(newest.size());
  for (const auto& [actor, entry] : newest) out.push_back(entry.second);
  return out;
}

}  // namespace col::replay
