// CreditLedger: shares the rate limiter's insert credit among the actors, so
// they pace their stepping instead of blocking in a write (pacing by credit,
// docs/architecture.md). It counts, per actor, the transitions the replay has
// taken off the wire, and turns the table's Credit into the InsertCredit
// message of col/insert_credit: every actor may have added up to
// processed + credit / active actors. The bounds are cumulative, so a late or
// repeated message never grants the same credit twice.
//
// Safe for concurrent use: the replay's ingest thread records, its credit
// thread grants.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <vector>

#include "idl/base/mutex.h"
#include "idl/proto/credit.pb.h"
#include "idl/proto/transitions.pb.h"
#include "replay/table.h"

namespace col::replay {

struct CreditLedgerConfig {
  // An actor that sent nothing for this long stops counting as active: the
  // others share its part of the credit (it keeps its count and gets a share
  // again when it asks).
  std::chrono::milliseconds actor_timeout{10000};
  // Actors remembered at most (ids come from the wire); the longest idle go first.
  size_t max_actors = 1024;
};

class CreditLedger {
 public:
  using Clock = std::chrono::steady_clock;

  explicit CreditLedger(CreditLedgerConfig config = {});

  // The replay took `chunk` off the wire (accepted or rejected: no longer in
  // flight). The actor's processed count is the chunk's steps_before + num_steps
  // when that is more than it had, so a chunk lost on the way (or one this
  // replay never saw, before a restart) does not hold the count back. Another
  // incarnation of the actor (a restarted process) restarts its count; so does
  // sequence 0 of an actor without one.
  void Processed(const TransitionChunk& chunk, Clock::time_point now);

  // The message for `credit` at `now` (sequence, wall_time and replay_incarnation
  // left to the sender). `connected` is how many transition writers are matched
  // (DDS): actors that are up but have not sent anything yet. The credit is shared
  // among at least that many, so the first actor to start cannot take a share
  // meant for the ones still starting (0: count only the active ones). `horizons`
  // (ReplayTable::Horizons) fill each listed actor's sequence horizons.
  InsertCredit Grant(const ReplayTable::Credit& credit, Clock::time_point now, int connected = 0,
                     const std::vector<StreamHorizon>& horizons = {}) const;

 private:
  struct Actor {
    uint64_t incarnation = 0;
    uint64_t processed = 0;
    Clock::time_point last_seen;
  };

  const CreditLedgerConfig config_;
  mutable Mutex mu_;
  std::map<uint32_t, Actor> actors_ COL_GUARDED_BY(mu_);
};

}  // namespace col::replay
