#include "replay/duplicate_filter.h"

#include <algorithm>
#include <string>

namespace col::replay {

DuplicateFilter::DuplicateFilter(const DuplicateFilterConfig& config) : config_(config) {
  COL_CHECK(config.episodes_per_stream > 0 && config.max_streams > 0);
}

int64_t DuplicateFilter::episodes() const {
  int64_t n = 0;
  for (const auto& [key, stream] : streams_) n += static_cast<int64_t>(stream.episodes.size());
  return n;
}

Status DuplicateFilter::Check(const TransitionChunk& c) const {
  auto it = streams_.find({c.actor_id(), c.incarnation()});
  if (it == streams_.end()) return Status::Ok();
  const uint64_t begin = c.first_step(), end = begin + c.num_steps();
  for (const Episode& e : it->second.episodes) {
    if (e.episode_id != c.episode_id()) continue;
    for (const auto& [b, r_end] : e.ranges) {
      if (end <= b || begin >= r_end) continue;
      return InvalidArgument("chunk of actor " + std::to_string(c.actor_id()) + " sequence " +
                             std::to_string(c.sequence()) + ": episode " +
                             std::to_string(c.episode_id()) + " steps " + std::to_string(begin) +
                             ".." + std::to_string(end - 1) + " repeat steps already accepted (" +
                             std::to_string(b) + " up to " + std::to_string(r_end - 1) +
                             "): a retransmitted chunk");
    }
    return Status::Ok();
  }
  return Status::Ok();
}

void DuplicateFilter::AddRange(std::vector<Range>* ranges, uint32_t begin, uint32_t end) {
  auto it = std::lower_bound(ranges->begin(), ranges->end(), Range{begin, end});
  it = ranges->insert(it, {begin, end});
  // Merge with the neighbours it touches.
  if (it != ranges->begin() && std::prev(it)->second >= it->first) {
    std::prev(it)->second = std::max(std::prev(it)->second, it->second);
    it = std::prev(ranges->erase(it));
  }
  while (std::next(it) != ranges->end() && std::next(it)->first <= it->second) {
    it->second = std::max(it->second, std::next(it)->second);
    ranges->erase(std::next(it));
  }
  if (ranges->size() > kMaxRanges) {
    (*ranges)[0].second = (*ranges)[1].second;
    ranges->erase(ranges->begin() + 1);
  }
}

void DuplicateFilter::Accept(const TransitionChunk& c) {
  const Key key{c.actor_id(), c.incarnation()};
  auto it = streams_.find(key);
  if (it == streams_.end()) {
    if (static_cast<int>(streams_.size()) >= config_.max_streams) {
      auto lru = std::min_element(
          streams_.begin(), streams_.end(),
          [](const auto& a, const auto& b) { return a.second.last_use < b.second.last_use; });
      streams_.erase(lru);
    }
    it = streams_.emplace(key, Stream{}).first;
    it->second.episodes.reserve(static_cast<size_t>(config_.episodes_per_stream));
  }
  Stream& s = it->second;
  s.last_use = ++tick_;
  const uint64_t end = static_cast<uint64_t>(c.first_step()) + c.num_steps();
  const auto next = static_cast<uint32_t>(std::min<uint64_t>(end, UINT32_MAX));
  for (Episode& e : s.episodes) {
    if (e.episode_id == c.episode_id()) {
      AddRange(&e.ranges, c.first_step(), next);
      e.last_use = tick_;
      return;
    }
  }
  Episode fresh{c.episode_id(), {{c.first_step(), next}}, tick_};
  if (static_cast<int>(s.episodes.size()) >= config_.episodes_per_stream) {
    auto lru = std::min_element(
        s.episodes.begin(), s.episodes.end(),
        [](const Episode& a, const Episode& b) { return a.last_use < b.last_use; });
    *lru = std::move(fresh);
  } else {
    s.episodes.push_back(std::move(fresh));
  }
}

void DuplicateFilter::Save(google::protobuf::RepeatedPtrField<ChunkStreamState>* out) const {
  out->Clear();
  std::vector<std::pair<uint64_t, const std::pair<const Key, Stream>*>> order;
  order.reserve(streams_.size());
  for (const auto& entry : streams_) order.emplace_back(entry.second.last_use, &entry);
  std::sort(order.begin(), order.end());
  for (const auto& [use, entry] : order) {
    ChunkStreamState* st = out->Add();
    st->set_actor_id(entry->first.first);
    st->set_incarnation(entry->first.second);
    std::vector<Episode> episodes = entry->second.episodes;
    std::sort(episodes.begin(), episodes.end(),
              [](const Episode& a, const Episode& b) { return a.last_use < b.last_use; });
    for (const Episode& e : episodes) {
      st->add_episode_id(e.episode_id);
      st->add_next_step(e.ranges.empty() ? 0 : e.ranges.back().second);
      st->add_range_count(static_cast<uint32_t>(e.ranges.size()));
      for (const auto& [b, end] : e.ranges) {
        st->add_range_begin(b);
        st->add_range_end(end);
      }
    }
  }
}

void DuplicateFilter::Restore(const google::protobuf::RepeatedPtrField<ChunkStreamState>& in) {
  streams_.clear();
  tick_ = 0;
  // Keep the newest max_streams streams and episodes_per_stream episodes of each.
  const int first_stream = std::max(0, in.size() - config_.max_streams);
  for (int i = first_stream; i < in.size(); ++i) {
    const ChunkStreamState& st = in.Get(i);
    Stream& s = streams_[{st.actor_id(), st.incarnation()}];
    s.episodes.clear();
    const int n = std::min(st.episode_id_size(), st.next_step_size());
    // Ranges when the checkpoint has them (all of them consistent), else [0, next_step).
    const bool ranged = st.range_count_size() == n && st.range_begin_size() == st.range_end_size();
    int r = 0;
    for (int k = 0; k < n; ++k) {
      Episode e{st.episode_id(k), {}, 0};
      if (ranged) {
        for (uint32_t j = 0; j < st.range_count(k) && r < st.range_begin_size(); ++j, ++r) {
          if (st.range_begin(r) < st.range_end(r)) {
            AddRange(&e.ranges, st.range_begin(r), st.range_end(r));
          }
        }
      } else if (st.next_step(k) > 0) {
        e.ranges.push_back({0, st.next_step(k)});
      }
      if (k < n - config_.episodes_per_stream) continue;
      e.last_use = ++tick_;
      s.episodes.push_back(std::move(e));
    }
    s.last_use = ++tick_;
  }
}

}  // namespace col::replay
