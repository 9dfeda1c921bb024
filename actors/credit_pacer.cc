#include "actors/credit_pacer.h"

#include <spdlog/spdlog.h>

#include "idl/base/clock.h"
#include "idl/dds/topics.h"

namespace col::actors {

Result<std::unique_ptr<CreditPacer>> CreditPacer::Create(dds::Participant& participant,
                                                         uint32_t actor_id, CreditGateConfig config,
                                                         uint64_t incarnation) {
  COL_ASSIGN_OR_RETURN(auto reader,
                       dds::Reader<InsertCredit>::Create(participant, dds::kInsertCredit));
  return std::unique_ptr<CreditPacer>(
      new CreditPacer(std::move(reader), actor_id, config, incarnation));
}

void CreditPacer::LogPacing(Pacing p) {
  if (logged_pacing_ == p) return;
  // Right after start the first credit may still be on its way.
  if (p == Pacing::kNone && !logged_pacing_ && Clock::now() - pacing_since_ < config_.stale_after) {
    return;
  }
  const auto now = Clock::now();
  if (logged_pacing_ == Pacing::kLost) {
    spdlog::info("insert credit from col-replay again after {:.1f} s", ToSeconds(now - logged_at_));
  }
  logged_pacing_ = p;
  logged_at_ = now;
  switch (p) {
    case Pacing::kNone:
      spdlog::warn(
          "no insert credit from col-replay on {} for {} ms (an older col-replay, or "
          "not discovered yet): stepping unpaced; chunks the replay holds back are "
          "retried",
          dds::kInsertCredit.spec.name, config_.stale_after.count());
      break;
    case Pacing::kUnlimited:
      spdlog::info("col-replay does not limit inserts: stepping unpaced");
      break;
    case Pacing::kLost:
      spdlog::warn(
          "no insert credit from col-replay for {} ms after it had come (it died, was "
          "stopped or is cut off): paused until it is back; the chunks it may lack are kept "
          "and sent again",
          config_.stale_after.count());
      break;
    case Pacing::kCredit:
      spdlog::info(
          "pacing by insert credit from col-replay: {} active actors share up to {} "
          "transitions",
          gate_.active_actors(), gate_.capacity_steps());
      break;
  }
}

void CreditPacer::Take(const InsertCredit& credit, Clock::time_point now) {
  // The replay republishes every 250 ms: a longer gap is worth a debug line.
  if (last_credit_ && now - last_credit_->first > std::chrono::milliseconds(500)) {
    spdlog::debug("insert credit {} arrived {:.0f} ms after credit {} (published {:.1f} ms ago)",
                  credit.sequence(), ToSeconds(now - last_credit_->first) * 1e3,
                  last_credit_->second, (UnixSeconds() - credit.wall_time()) * 1e3);
  }
  last_credit_ = {now, credit.sequence()};
  gate_.Update(credit, now);
  ++credits_taken_;
}

Result<bool> CreditPacer::MayStep(uint64_t added, uint64_t sent, int num_envs,
                                  const std::function<Status()>& on_pause,
                                  const std::function<Status()>& between) {
  COL_ASSIGN_OR_RETURN(auto credits, credit_->Take());
  auto now = Clock::now();
  if (!credits.empty()) Take(credits.back(), now);
  if (!last_credit_ && credit_->matched_writers() > 0 &&
      now - pacing_since_ < config_.stale_after) {
    // The replay publishes credit (a writer is matched) but none has arrived yet
    // (at most its 250 ms heartbeat after discovery): wait for it rather than
    // step unpaced into what the other actors were granted.
    COL_ASSIGN_OR_RETURN(credits, credit_->WaitTake(std::chrono::milliseconds(1)));
    if (!credits.empty()) Take(credits.back(), Clock::now());
    return false;
  }
  LogPacing(gate_.pacing(now));
  if (gate_.MayStep(added, num_envs, now, sent)) {
    if (paused_since_) {
      wait_s_ += ToSeconds(now - *paused_since_);
      paused_since_.reset();
    }
    return true;
  }
  if (!paused_since_) {
    paused_since_ = now;
    ++pauses_;
    if (on_pause) COL_RETURN_IF_ERROR(on_pause());
  }
  if (between) COL_RETURN_IF_ERROR(between());
  COL_ASSIGN_OR_RETURN(credits, credit_->WaitTake(std::chrono::milliseconds(1)));
  if (!credits.empty()) Take(credits.back(), Clock::now());
  return false;
}

}  // namespace col::actors
