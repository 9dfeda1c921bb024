#include "actors/pilot_seat.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <utility>

#include "idl/base/clock.h"
#include "idl/dds/topics.h"

namespace col::actors {
namespace {

double PaceOf(const EnvironmentSpec& spec, const PilotSeatConfig& c) {
  if (c.steps_per_second > 0) return c.steps_per_second;
  return spec.steps_per_second > 0 ? spec.steps_per_second : 50.0;
}

}  // namespace

Result<std::unique_ptr<PilotSeat>> PilotSeat::Create(dds::Participant& participant,
                                                     uint32_t actor_id, const EnvironmentSpec& spec,
                                                     const PilotSeatConfig& config) {
  if (config.takeover.pilot_timeout.count() <= 0) {
    return InvalidArgument("pilot_timeout: must be positive");
  }
  if (config.takeover.max_watchers < 1) return InvalidArgument("max_watchers: must be >= 1");
  if (config.steps_per_second < 0) return InvalidArgument("steps_per_second: must be >= 0");
  if (config.hold_wait_periods < 1) return InvalidArgument("hold_wait_periods: must be >= 1");
  COL_ASSIGN_OR_RETURN(auto commands,
                       dds::Reader<PilotCommand>::Create(participant, dds::kPilotCommands));
  COL_ASSIGN_OR_RETURN(auto live, dds::Writer<ActorLive>::Create(participant, dds::kActorLive));
  return std::unique_ptr<PilotSeat>(
      new PilotSeat(std::move(commands), std::move(live), actor_id, spec, config));
}

PilotSeat::PilotSeat(dds::Reader<PilotCommand> commands, dds::Writer<ActorLive> live,
                     uint32_t actor_id, const EnvironmentSpec& spec, const PilotSeatConfig& config)
    : commands_(std::move(commands)),
      live_(std::move(live)),
      actor_id_(actor_id),
      address_(fmt::format("col-actor/{}", actor_id)),
      spec_proto_(spec.ToProto()),
      config_(config),
      steps_per_second_(PaceOf(spec, config)),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(1.0 / steps_per_second_))),
      takeover_(address_, spec, config.takeover),
      last_step_(Clock::now() - period_) {}

void PilotSeat::HandleAll(const std::vector<PilotCommand>& commands) {
  const auto now = Clock::now();
  for (const PilotCommand& c : commands) {
    if (c.target() == address_) takeover_.Handle(c, now);
  }
  takeover_.Expire(now);
  const bool watched = takeover_.watched();
  if (watched != was_watched_) {
    if (watched) {
      spdlog::info("watched by a pilot: stepping in real time ({:.0f} steps/s)", steps_per_second_);
    } else {
      spdlog::info("no pilot watching: back to full speed");
    }
    was_watched_ = watched;
  }
}

Status PilotSeat::Poll() {
  // Unwatched, the actor steps at full speed: look for commands every few ms,
  // not at every step.
  const auto now = Clock::now();
  if (!takeover_.watched() && now - last_poll_ < kIdlePollPeriod) return Status::Ok();
  last_poll_ = now;
  COL_ASSIGN_OR_RETURN(auto commands, commands_->Take());
  HandleAll(commands);
  Publish(nullptr);
  return Status::Ok();
}

Status PilotSeat::WaitForStep() {
  for (;;) {
    if (!takeover_.watched()) return Status::Ok();
    const Takeover::Action* a = takeover_.action();
    Clock::time_point due;
    if (a != nullptr && a->fresh) {
      due = last_step_ + period_ / 2;
    } else if (takeover_.held()) {
      due = last_step_ +
            std::chrono::duration_cast<Clock::duration>(period_ * config_.hold_wait_periods);
    } else {
      due = last_step_ + period_;
    }
    const auto now = Clock::now();
    if (now >= due) return Status::Ok();
    // Wakes at once on a command (a fresh action ends the wait).
    const auto wait = std::chrono::ceil<std::chrono::milliseconds>(due - now);
    COL_ASSIGN_OR_RETURN(auto commands, commands_->WaitTake(wait));
    HandleAll(commands);
    Publish(nullptr);
  }
}

bool PilotSeat::PilotAction(std::span<const float> /*obs*/, std::span<float> action) {
  const Takeover::Action* a = takeover_.action();
  if (a == nullptr) return false;
  std::copy(a->values.begin(), a->values.end(), action.begin());
  applied_sequence_ = a->sequence;
  applied_send_ns_ = a->send_time_ns;
  applied_ns_ = UnixNanos();
  if (a->fresh && a->send_time_ns > 0 && applied_ns_ >= a->send_time_ns) {
    latencies_ms_.push_back(static_cast<double>(applied_ns_ - a->send_time_ns) * 1e-6);
  }
  return true;
}

void PilotSeat::Stepped(const CockpitStep& s) {
  last_step_ = Clock::now();
  const uint32_t hold_steps = takeover_.hold_steps() + (s.by_pilot ? 1 : 0);
  const std::string pilot = takeover_.holder();
  if (s.by_pilot) takeover_.PilotStepped();
  if (!takeover_.watched()) return;
  LiveStep step;
  step.set_episode_id(s.episode_id);
  step.set_step(s.index);
  step.set_seed(s.seed);
  step.mutable_obs()->Add(s.step->obs.begin(), s.step->obs.end());
  step.mutable_action()->Add(s.step->action.begin(), s.step->action.end());
  step.set_reward(s.step->reward);
  step.mutable_next_obs()->Add(s.step->next_obs.begin(), s.step->next_obs.end());
  step.set_terminal(s.step->terminal);
  step.set_truncated(s.step->truncated);
  step.set_episode_return(s.episode_return);
  step.set_controller(s.by_pilot ? CONTROLLER_PILOT : CONTROLLER_POLICY);
  step.set_policy_version(s.step->policy_version);
  step.set_applied_time_ns(s.by_pilot ? applied_ns_ : UnixNanos());
  if (s.by_pilot) {
    step.set_action_sequence(applied_sequence_);
    step.set_action_send_time_ns(applied_send_ns_);
    step.set_hold_steps(hold_steps);
    step.set_pilot(pilot);
  }
  Publish(&step);
}

void PilotSeat::Publish(const LiveStep* step) {
  std::vector<PilotReply> replies = takeover_.TakeReplies();
  if (step == nullptr && replies.empty()) return;
  ActorLive m;
  m.set_actor_id(actor_id_);
  m.set_source(address_);
  m.set_wall_time(UnixSeconds());
  *m.mutable_env() = spec_proto_;
  m.set_steps_per_second(steps_per_second_);
  m.set_controller(takeover_.held() ? CONTROLLER_PILOT : CONTROLLER_POLICY);
  m.set_holder(takeover_.holder());
  for (const std::string& w : takeover_.watchers()) m.add_watchers(w);
  for (PilotReply& r : replies) {
    spdlog::info("pilot {}: {}{}", r.pilot(), r.accepted() ? "" : "refused: ", r.message());
    *m.add_replies() = std::move(r);
  }
  if (step != nullptr) *m.mutable_step() = *step;
  // A pilot that lost a frame sees the next; the actor keeps stepping.
  if (Status st = live_->Write(m); !st.ok() && send_log_.ShouldLog("live")) {
    spdlog::warn("live state not sent: {}", st.ToString());
  }
}

}  // namespace col::actors
