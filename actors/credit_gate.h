// CreditGate: an actor's side of pacing by insert credit. It keeps the newest
// InsertCredit from col-replay and says, between steps, whether the actor may
// step on or should pause (and keep polling weights and control) until the
// replay's rate limiter has room, so no chunk waits in a write. Without fresh
// credit (an older col-replay, one not discovered yet, or one that went quiet)
// it lets every step through: the replay's back-pressure then applies as before;
// but credit that came and stopped pauses the actor until it comes again.
//
// Not thread-safe: one owner (the actor's stepping thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>

#include "idl/proto/credit.pb.h"

namespace col::actors {

struct CreditGateConfig {
  // Credit older than this is ignored: the actor steps unpaced, or pauses (below).
  std::chrono::milliseconds stale_after{5000};
  // When credit that came stops coming (the replay died, was stopped or cut off),
  // pause until it is back instead of stepping unpaced into a replay that is not
  // there (the chunks would only wait in the actor's retention, or be lost).
  bool pause_when_lost = true;
  // A paused actor resumes once this many transitions are granted (capped to
  // half its share of the credit capacity), so it sends chunks, not single steps.
  int64_t resume_steps = 64;
};

// How the actor is paced right now.
enum class Pacing {
  kNone,       // no fresh credit: unpaced, the replay's back-pressure applies
  kUnlimited,  // the replay never holds inserts: unpaced
  kCredit,     // paced by the credit
  kLost,       // credit came and stopped: paused until it is back (pause_when_lost)
};
std::string_view PacingName(Pacing p);

class CreditGate {
 public:
  using Clock = std::chrono::steady_clock;

  // `incarnation`: this actor process's nonce (TransitionChunk.incarnation); a
  // grant listed for another incarnation of the same actor id is not this one's.
  CreditGate(uint32_t actor_id, CreditGateConfig config, uint64_t incarnation = 0);

  // Takes the newest credit message, received at `now`.
  void Update(const InsertCredit& credit, Clock::time_point now);

  // True when the actor, which has added `added` transitions since its chunk
  // sequence 0 and sent `sent` of them in chunks, may add `steps` more now.
  // Remembers a refusal: a paused actor resumes only when resume_steps (capped)
  // are granted.
  bool MayStep(uint64_t added, int64_t steps, Clock::time_point now, uint64_t sent = 0);

  Pacing pacing(Clock::time_point now) const;
  bool paused() const { return paused_; }
  // Transitions this actor may still add (limit minus added; may be negative),
  // from the newest credit; 0 without one. An actor the credit does not list (it
  // has sent nothing this replay took: a new actor, or one whose replay was
  // restarted) may add the newcomer's share beyond what it has sent.
  int64_t Available(uint64_t added, uint64_t sent = 0) const;
  // This actor's grant in the newest credit (nullptr: not listed, or none).
  const ActorCredit* Grant() const;
  // The newest credit (nullptr before the first).
  const InsertCredit* credit() const { return credit_ ? &*credit_ : nullptr; }
  // Active actors sharing the credit, from the newest message (0 without one).
  uint32_t active_actors() const { return credit_ ? credit_->active_actors() : 0; }
  uint64_t capacity_steps() const { return credit_ ? credit_->capacity_steps() : 0; }

 private:
  const uint32_t actor_id_;
  const CreditGateConfig config_;
  const uint64_t incarnation_;
  std::optional<InsertCredit> credit_;
  Clock::time_point received_;
  bool paused_ = false;
};

}  // namespace col::actors
