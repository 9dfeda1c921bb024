// SequenceHorizons: how far each actor's chunk sequence has been taken off the
// wire, so the actors know what to send again (docs/reliability.md, "A killed
// replay"). Per actor incarnation (a "stream") it keeps the contiguous horizon
// (every sequence below it was taken: accepted or rejected) and the sequences
// taken above a gap; the durable horizon is what the newest checkpoint holds.
//
// Memory is bounded: at most max_streams streams (the least recently used go
// first) and max_above sequences above a gap per stream (when a stream has more,
// the gap is given up as lost: the horizon moves to the lowest one kept and the
// skipped sequences are counted). Not thread-safe: one owner (a ReplayTable,
// under its lock).
#pragma once

#include <google/protobuf/repeated_ptr_field.h>

#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "idl/proto/checkpoint.pb.h"

namespace col::replay {

struct SequenceHorizonsConfig {
  int max_streams = 4096;
  int max_above = 4096;
};

// One stream's horizons, as the insert credit carries them (ActorCredit).
struct StreamHorizon {
  uint32_t actor_id = 0;
  uint64_t incarnation = 0;
  uint64_t received = 0;   // every sequence below was taken
  uint64_t after_gap = 0;  // lowest sequence taken above `received` (0 = none)
  uint64_t durable = 0;    // every sequence below is in the newest durable checkpoint
};

class SequenceHorizons {
 public:
  explicit SequenceHorizons(const SequenceHorizonsConfig& config = {});

  // The chunk `sequence` of (actor, incarnation) was taken off the wire. Returns
  // how many sequences it skipped past the highest taken before (chunks missing
  // on the way: ReplayStats.chunk_sequence_gaps); 0 for one sent again.
  uint64_t Taken(uint32_t actor, uint64_t incarnation, uint64_t sequence);

  // The contiguous horizons now, for a checkpoint (least recently used first).
  void Save(google::protobuf::RepeatedPtrField<ChunkStreamHorizon>* out) const;
  // Replaces the state with a checkpoint's: its horizons are both taken and durable.
  void Restore(const google::protobuf::RepeatedPtrField<ChunkStreamHorizon>& in);
  // A checkpoint holding `saved` (what Save wrote) is now durable.
  void MarkDurable(const google::protobuf::RepeatedPtrField<ChunkStreamHorizon>& saved);

  // Per actor id, its most recently used stream.
  std::vector<StreamHorizon> Newest() const;

  // Sequences given up as lost (a gap held with more than max_above taken above it).
  uint64_t given_up() const { return given_up_; }
  int64_t streams() const { return static_cast<int64_t>(streams_.size()); }

 private:
  using Key = std::pair<uint32_t, uint64_t>;  // actor_id, incarnation
  struct Stream {
    uint64_t next = 0;
    uint64_t end = 0;  // one past the highest sequence taken
    std::set<uint64_t> above;
    uint64_t durable = 0;
    uint64_t last_use = 0;
  };
  Stream& Get(const Key& key);

  const SequenceHorizonsConfig config_;
  std::map<Key, Stream> streams_;
  uint64_t tick_ = 0;
  uint64_t given_up_ = 0;
};

}  // namespace col::replay
