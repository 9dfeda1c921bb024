#include "replay/insert_credit.h"

#include <algorithm>

namespace col::replay {

CreditLedger::CreditLedger(CreditLedgerConfig config) : config_(config) {}

void CreditLedger::Processed(const TransitionChunk& chunk, Clock::time_point now) {
  MutexLock lock(&mu_);
  auto [it, added] = actors_.try_emplace(chunk.actor_id());
  Actor& actor = it->second;
  if (actor.incarnation != chunk.incarnation() ||
      (chunk.incarnation() == 0 && chunk.sequence() == 0)) {
    actor.incarnation = chunk.incarnation();
    actor.processed = 0;
  }
  actor.processed = std::max(actor.processed, chunk.steps_before() + chunk.num_steps());
  actor.last_seen = now;
  if (added && actors_.size() > config_.max_actors) {
    auto idle = std::min_element(actors_.begin(), actors_.end(), [](const auto& a, const auto& b) {
      return a.second.last_seen < b.second.last_seen;
    });
    actors_.erase(idle);
  }
}

InsertCredit CreditLedger::Grant(const ReplayTable::Credit& credit, Clock::time_point now,
                                 int connected, const std::vector<StreamHorizon>& horizons) const {
  InsertCredit m;
  auto fill_horizons = [&](ActorCredit* c, uint64_t incarnation) {
    for (const StreamHorizon& h : horizons) {
      if (h.actor_id != c->actor_id() || h.incarnation != incarnation) continue;
      c->set_incarnation(h.incarnation);
      c->set_received_sequence(h.received);
      c->set_received_after_gap(h.after_gap);
      c->set_durable_sequence(h.durable);
    }
  };
  if (credit.unlimited) {
    // No pacing, but the horizons still tell the actors what to keep and send again.
    m.set_unlimited(true);
    for (const StreamHorizon& h : horizons) {
      ActorCredit* c = m.add_actors();
      c->set_actor_id(h.actor_id);
      fill_horizons(c, h.incarnation);
    }
    return m;
  }
  const uint64_t steps = static_cast<uint64_t>(std::max<int64_t>(0, credit.steps));
  m.set_credit_steps(steps);
  m.set_capacity_steps(static_cast<uint64_t>(std::max<int64_t>(credit.steps, credit.capacity)));
  MutexLock lock(&mu_);
  auto active = [&](const Actor& a) { return now - a.last_seen <= config_.actor_timeout; };
  const uint64_t n = static_cast<uint64_t>(std::count_if(
      actors_.begin(), actors_.end(), [&](const auto& a) { return active(a.second); }));
  // Connected actors that have not sent yet are counted as sharing (an actor
  // that is active but not connected any more still counts until it times out).
  const uint64_t sharing = std::max<uint64_t>(n, static_cast<uint64_t>(std::max(0, connected)));
  m.set_active_actors(static_cast<uint32_t>(sharing));
  // An actor outside the active set gets the share it would have if it joined.
  const uint64_t share = steps / std::max<uint64_t>(1, sharing);
  const uint64_t joining_share = steps / std::max(n + 1, sharing);
  for (const auto& [id, a] : actors_) {
    ActorCredit* c = m.add_actors();
    c->set_actor_id(id);
    c->set_processed_steps(a.processed);
    c->set_limit_steps(a.processed + (active(a) ? share : joining_share));
    c->set_incarnation(a.incarnation);
    fill_horizons(c, a.incarnation);
  }
  m.set_new_actor_limit_steps(joining_share);
  return m;
}

}  // namespace col::replay
