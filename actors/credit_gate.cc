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
    case Pacing::kLost:
      return "lost";
  }
  return "?";
}

CreditGate::CreditGate(uint32_t actor_id, CreditGateConfig config, uint64_t incarnation)
    : actor_id_(actor_id), config_(config), incarnation_(incarnation) {}

void CreditGate::Update(const InsertCredit& credit, Clock::time_point now) {
  credit_ = credit;
  received_ = now;
}

Pacing CreditGate::pacing(Clock::time_point now) const {
  if (!credit_) return Pacing::kNone;
  if (now - received_ > config_.stale_after) {
    return config_.pause_when_lost ? Pacing::kLost : Pacing::kNone;
  }
  return credit_->unlimited() ? Pacing::kUnlimited : Pacing::kCredit;
}

const ActorCredit* CreditGate::Grant() const {
  if (!credit_) return nullptr;
  for (const ActorCredit& a : credit_->actors()) {
    if (a.actor_id() != actor_id_) continue;
    const bool other = a.incarnation() != 0 && incarnation_ != 0 && a.incarnation() != incarnation_;
    return other ? nullptr : &a;
  }
  return nullptr;
}

int64_t CreditGate::Available(uint64_t added, uint64_t sent) const {
  if (!credit_) return 0;
  if (const ActorCredit* a = Grant()) {
    return static_cast<int64_t>(a->limit_steps()) - static_cast<int64_t>(added);
  }
  // Not listed: what it sent is not counted anywhere yet, only its open steps.
  return static_cast<int64_t>(credit_->new_actor_limit_steps()) -
         static_cast<int64_t>(added - std::min(added, sent));
}

bool CreditGate::MayStep(uint64_t added, int64_t steps, Clock::time_point now, uint64_t sent) {
  const Pacing p = pacing(now);
  if (p == Pacing::kLost) {
    paused_ = true;
    return false;
  }
  if (p != Pacing::kCredit) {
    paused_ = false;
    return true;
  }
  int64_t need = steps;
  if (paused_) {
    // An actor not listed yet would join the active ones.
    const bool listed = Grant() != nullptr;
    const int64_t sharing = std::max<int64_t>(1, credit_->active_actors() + (listed ? 0 : 1));
    const int64_t share_capacity = static_cast<int64_t>(credit_->capacity_steps()) / sharing;
    need = std::max(steps, std::min(config_.resume_steps, share_capacity / 2));
  }
  paused_ = Available(added, sent) < need;
  return !paused_;
}

}  // namespace col::actors
