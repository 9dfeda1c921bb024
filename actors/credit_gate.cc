#include "actors/credit_gate.h"

#include <algorithm>

namespace col::actors {

std::string_view PacingName(Pacing p) {
  switch (p) {
    case Pacing::kNone:
      return "none";
    case Pacing::kUnlimited:
      return "unlimited";
    case Pacing::kCredit:
      return "credit";
  }
  return "?";
}

CreditGate::CreditGate(uint32_t actor_id, CreditGateConfig config)
    : actor_id_(actor_id), config_(config) {}

void CreditGate::Update(const InsertCredit& credit, Clock::time_point now) {
  credit_ = credit;
  received_ = now;
}

Pacing CreditGate::pacing(Clock::time_point now) const {
  if (!credit_ || now - received_ > config_.stale_after) return Pacing::kNone;
  return credit_->unlimited() ? Pacing::kUnlimited : Pacing::kCredit;
}

int64_t CreditGate::Available(uint64_t added) const {
  if (!credit_) return 0;
  uint64_t limit = credit_->new_actor_limit_steps();
  for (const ActorCredit& a : credit_->actors()) {
    if (a.actor_id() == actor_id_) {
      limit = a.limit_steps();
      break;
    }
  }
  return static_cast<int64_t>(limit) - static_cast<int64_t>(added);
}

bool CreditGate::MayStep(uint64_t added, int64_t steps, Clock::time_point now) {
  if (pacing(now) != Pacing::kCredit) {
    paused_ = false;
    return true;
  }
  int64_t need = steps;
  if (paused_) {
    // An actor not listed yet would join the active ones.
    bool listed = false;
    for (const ActorCredit& a : credit_->actors()) listed = listed || a.actor_id() == actor_id_;
    const int64_t sharing = std::max<int64_t>(1, credit_->active_actors() + (listed ? 0 : 1));
    const int64_t share_capacity = static_cast<int64_t>(credit_->capacity_steps()) / sharing;
    need = std::max(steps, std::min(config_.resume_steps, share_capacity / 2));
  }
  paused_ = Available(added) < need;
  return !paused_;
}

}  // namespace col::actors
