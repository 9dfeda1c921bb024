// DuplicateFilter: recognises a TransitionChunk the replay has already accepted
// (a retransmit: a write the sender retried after a timeout although it had gone
// through, or a chunk an actor sent again to a restarted replay). The key is
// (actor_id, incarnation, episode_id) and the chunk's steps [first_step,
// first_step + num_steps): a chunk overlapping steps of the episode already
// accepted is a repeat. The accepted steps are kept as ranges, so a chunk that
// arrives after later ones of its episode (it was lost and sent again) is new
// data. `incarnation` is the nonce an actor process draws at start, so a
// restarted actor (same actor_id, episodes and steps from 0 again) is new data.
//
// Memory is bounded: per actor incarnation (a "stream") the episodes_per_stream
// most recently active episodes, and at most max_streams streams; the least
// recently used are forgotten first, and a retransmit of a forgotten episode is
// accepted again. Not thread-safe: one owner (a ReplayTable, under its lock).
#pragma once

#include <google/protobuf/repeated_ptr_field.h>

#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "idl/base/status.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/transitions.pb.h"

namespace col::replay {

struct DuplicateFilterConfig {
  // Episodes remembered per actor incarnation; must exceed the environments one
  // actor steps at once (its open episodes), or a long episode may be forgotten.
  int episodes_per_stream = 64;
  // Actor incarnations remembered in all (a restarted actor is a new one).
  int max_streams = 4096;
};

class DuplicateFilter {
 public:
  explicit DuplicateFilter(const DuplicateFilterConfig& config = {});

  // Ok, or InvalidArgument saying which accepted steps the chunk repeats.
  // REQUIRES: the chunk passed ValidateChunk (num_steps > 0).
  Status Check(const TransitionChunk& chunk) const;
  // Records an accepted chunk.
  void Accept(const TransitionChunk& chunk);

  // Checkpoint state, least recently used stream first.
  void Save(google::protobuf::RepeatedPtrField<ChunkStreamState>* out) const;
  // Replaces the state (what Save wrote; excess entries are dropped).
  void Restore(const google::protobuf::RepeatedPtrField<ChunkStreamState>& in);

  // Streams and episodes remembered now.
  int64_t streams() const { return static_cast<int64_t>(streams_.size()); }
  int64_t episodes() const;

 private:
  using Key = std::pair<uint32_t, uint64_t>;    // actor_id, incarnation
  using Range = std::pair<uint32_t, uint32_t>;  // steps [first, second)
  struct Episode {
    uint64_t episode_id = 0;
    std::vector<Range> ranges;  // accepted steps, ascending, disjoint, not adjacent
    uint64_t last_use = 0;
  };
  // Adds [begin, end) to `ranges`, merging; at most kMaxRanges (the two lowest
  // merge, the steps between them then count as accepted).
  static void AddRange(std::vector<Range>* ranges, uint32_t begin, uint32_t end);
  static constexpr size_t kMaxRanges = 16;
  struct Stream {
    std::vector<Episode> episodes;  // at most episodes_per_stream; linear scan
    uint64_t last_use = 0;
  };

  const DuplicateFilterConfig config_;
  std::map<Key, Stream> streams_;
  uint64_t tick_ = 0;  // use counter for least-recently-used eviction
};

}  // namespace col::replay
