#include "actors/takeover.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace col::actors {

Takeover::Takeover(std::string self, const EnvironmentSpec& spec, TakeoverConfig config)
    : self_(std::move(self)), spec_(spec), config_(config) {
  COL_CHECK(config_.pilot_timeout.count() > 0);
  COL_CHECK(config_.max_watchers > 0);
}

const std::string& Takeover::holder() const {
  static const std::string kNone;
  return holder_ ? *holder_ : kNone;
}

std::vector<std::string> Takeover::watchers() const {
  std::vector<std::string> out;
  for (const auto& [pilot, heard] : watchers_) out.push_back(pilot);
  return out;
}

std::vector<PilotReply> Takeover::TakeReplies() { return std::exchange(replies_, {}); }

void Takeover::Reply(const PilotCommand& c, bool accepted, std::string message) {
  PilotReply& r = replies_.emplace_back();
  r.set_pilot(c.pilot());
  r.set_sequence(c.sequence());
  r.set_kind(c.kind());
  r.set_accepted(accepted);
  r.set_message(std::move(message));
  if (!accepted) ++refusals_;
}

void Takeover::News(const std::string& pilot, PilotCommandKind kind, std::string message) {
  PilotReply& r = replies_.emplace_back();
  r.set_pilot(pilot);
  r.set_kind(kind);
  r.set_accepted(true);
  r.set_message(std::move(message));
}

std::string Takeover::HeldBy() const {
  return holder_ ? fmt::format("held by pilot {} ({} steps so far)", *holder_, hold_steps_)
                 : "driven by its policy";
}

void Takeover::Release(const std::string& why) {
  if (!holder_) return;
  News(*holder_, PILOT_RELEASE,
       fmt::format("{}: control back to the policy after {} pilot steps: {}", self_, hold_steps_,
                   why));
  holder_.reset();
  action_.reset();
  max_steps_ = 0;
  hold_steps_ = 0;
}

std::optional<std::string> Takeover::CheckAction(const PilotCommand& c) const {
  if (c.action_size() != spec_.action_dim) {
    return fmt::format("{}: action has {} values, env {} takes {}", self_, c.action_size(),
                       spec_.name, spec_.action_dim);
  }
  for (int i = 0; i < c.action_size(); ++i) {
    if (!std::isfinite(c.action(i))) {
      return fmt::format("{}: action value {} is {}", self_, i, c.action(i));
    }
  }
  if (action_ && c.sequence() <= action_->sequence) {
    return fmt::format("{}: action sequence {} is not after {} (late or repeated)", self_,
                       c.sequence(), action_->sequence);
  }
  return std::nullopt;
}

void Takeover::SetAction(const PilotCommand& c) {
  Action a;
  a.values.resize(static_cast<size_t>(spec_.action_dim));
  for (int i = 0; i < spec_.action_dim; ++i) {
    const auto k = static_cast<size_t>(i);
    a.values[k] = std::clamp(c.action(i), spec_.action_low[k], spec_.action_high[k]);
  }
  a.sequence = c.sequence();
  a.send_time_ns = c.send_time_ns();
  a.fresh = true;
  action_ = std::move(a);
}

void Takeover::Handle(const PilotCommand& c, Clock::time_point now) {
  if (c.pilot().empty() || c.kind() == PILOT_UNSPECIFIED) {
    ++ignored_;
    return;
  }
  const bool known = watchers_.count(c.pilot()) > 0;
  const bool holds = holder_ && *holder_ == c.pilot();
  if (known) watchers_[c.pilot()] = now;
  switch (c.kind()) {
    case PILOT_WATCH:
    case PILOT_TAKE_CONTROL:
      if (!known) {
        if (static_cast<int>(watchers_.size()) >= config_.max_watchers) {
          Reply(c, false,
                fmt::format("{} has {} pilots watching already (the most it takes)", self_,
                            watchers_.size()));
          return;
        }
        watchers_[c.pilot()] = now;
      }
      if (c.kind() == PILOT_WATCH) {
        Reply(c, true, fmt::format("watching {}, {}", self_, HeldBy()));
        return;
      }
      if (holder_ && !holds) {
        Reply(c, false,
              fmt::format("{} is {}; try again when it gives control back", self_, HeldBy()));
        return;
      }
      if (c.action_size() > 0) {
        if (auto why = CheckAction(c)) {
          Reply(c, false, *why);
          return;
        }
      }
      if (!holds) {
        holder_ = c.pilot();
        hold_steps_ = 0;
        action_.reset();
        ++takeovers_;
      }
      max_steps_ = c.max_steps();
      if (c.action_size() > 0) SetAction(c);
      Reply(c, true,
            max_steps_ > 0 ? fmt::format("you hold {} for at most {} steps", self_, max_steps_)
                           : fmt::format("you hold {} until you give it back", self_));
      return;
    case PILOT_UNWATCH:
      if (holds) Release("the pilot stopped watching");
      if (known) watchers_.erase(c.pilot());
      Reply(c, known, known ? "stopped watching " + self_ : "you were not watching " + self_);
      return;
    case PILOT_RELEASE:
      if (!holds) {
        Reply(c, false, fmt::format("you do not hold {}: it is {}", self_, HeldBy()));
        return;
      }
      Release("given back by the pilot");
      return;
    case PILOT_ACTION:
      if (!holds) {
        ++ignored_;  // late actions after a release or timeout: the stream shows the holder
        return;
      }
      if (auto why = CheckAction(c)) {
        Reply(c, false, *why);
        return;
      }
      SetAction(c);
      return;
    case PILOT_HEARTBEAT:
      if (!known) ++ignored_;
      return;
    default:
      ++ignored_;
      return;
  }
}

void Takeover::Expire(Clock::time_point now) {
  for (auto it = watchers_.begin(); it != watchers_.end();) {
    const auto silent = std::chrono::duration_cast<std::chrono::milliseconds>(now - it->second);
    if (silent < config_.pilot_timeout) {
      ++it;
      continue;
    }
    if (holder_ && *holder_ == it->first) {
      ++timeouts_;
      Release(fmt::format("no command or heartbeat from the pilot for {} ms (timeout {} ms)",
                          silent.count(), config_.pilot_timeout.count()));
    }
    it = watchers_.erase(it);
  }
}

void Takeover::PilotStepped() {
  if (!holder_) return;
  if (action_) action_->fresh = false;
  ++hold_steps_;
  if (max_steps_ > 0 && hold_steps_ >= max_steps_) {
    Release(fmt::format("its {} steps are done", max_steps_));
  }
}

}  // namespace col::actors
