// RetainedChunks: the chunks an actor has sent that are not yet inside a durable
// replay checkpoint, kept to send again (docs/reliability.md, "A killed
// replay"). The replay's insert credit says, per actor incarnation, how far its
// sequence was taken (received), where a gap of lost chunks ends (after_gap) and
// what its newest durable checkpoint holds (durable). From that the actor
// forgets what is durable and sends again:
//   - everything the replay lacks when a new replay (another replay incarnation)
//     took over: a restarted replay has only its checkpoint;
//   - the missing chunks [received, after_gap) when the oldest of them was sent
//     longer than resend_after ago (lost on the way: a stopped replay, a
//     partition).
// The replay's duplicate filter drops whatever it already had.
//
// Memory is bounded by max_bytes: when a new chunk would exceed it, the oldest
// are dropped unsent-again and counted (a replay restart would then lose them;
// the actor logs it). Not thread-safe: one owner (the actor's stepping thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <vector>

#include "idl/proto/credit.pb.h"
#include "idl/proto/transitions.pb.h"

namespace col::actors {

struct RetentionConfig {
  // Most bytes of chunks kept (0 = keep nothing: a replay restart loses what its
  // last checkpoint did not hold).
  uint64_t max_bytes = 64ull << 20;
  // A missing chunk is sent again when it was sent this long ago and the replay
  // still lacks it.
  std::chrono::milliseconds resend_after{5000};
};

class RetainedChunks {
 public:
  using Clock = std::chrono::steady_clock;

  explicit RetainedChunks(const RetentionConfig& config) : config_(config) {}

  // Keeps a copy of `chunk`, sent at `now`.
  void Sent(const TransitionChunk& chunk, Clock::time_point now);

  // Takes the replay's newest credit: forgets what is durable and returns, oldest
  // first, the chunks to send again now (each marked sent again at `now`).
  // `grant` is this actor's entry in it, or nullptr when not listed (a new replay
  // that has nothing of this actor: everything kept goes again).
  std::vector<const TransitionChunk*> Update(const InsertCredit& credit, const ActorCredit* grant,
                                             Clock::time_point now);

  size_t size() const { return kept_.size(); }
  uint64_t bytes() const { return bytes_; }
  // Chunks and transitions dropped because max_bytes was reached.
  uint64_t dropped_chunks() const { return dropped_chunks_; }
  uint64_t dropped_steps() const { return dropped_steps_; }
  // Chunks sent again, in all.
  uint64_t resent() const { return resent_; }
  // Times a new replay incarnation was seen (not counting the first).
  uint64_t replay_restarts() const { return replay_restarts_; }
  // The last Update found missing, at the same replay, a chunk it had already
  // sent again: the copy went missing too, so the way to that replay is suspect
  // (the actor then opens a new transitions writer).
  bool lost_again() const { return lost_again_; }

  // The bytes a chunk counts for.
  static uint64_t Bytes(const TransitionChunk& chunk);

 private:
  struct Kept {
    TransitionChunk chunk;
    Clock::time_point sent;
    bool sent_again = false;
  };

  const RetentionConfig config_;
  std::deque<Kept> kept_;  // in sequence order
  uint64_t bytes_ = 0;
  uint64_t replay_incarnation_ = 0;  // of the newest credit (0 = none yet)
  uint64_t dropped_chunks_ = 0;
  uint64_t dropped_steps_ = 0;
  uint64_t resent_ = 0;
  uint64_t replay_restarts_ = 0;
  bool lost_again_ = false;
};

}  // namespace col::actors
