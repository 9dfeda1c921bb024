// Takeover: the rules of who watches and who drives one actor, decided from the
// pilots' commands and the time they arrived, with no DDS and no clock of its
// own (PilotSeat feeds it; unit tests drive it directly):
//   - any number of pilots (up to max_watchers) may watch; one may hold control;
//   - a pilot asking for control while another holds it is refused, with the
//     holder's name;
//   - the holder's actions (sequence increasing, action_dim finite values,
//     clipped to the env's bounds) drive the steps until it gives control back,
//     its max_steps pilot-driven steps are done, or it falls silent;
//   - a pilot that sends nothing (no command, no heartbeat) for pilot_timeout
//     stops watching, and control goes back to the policy if it held it.
// Every answer and every such change is a PilotReply for the pilot concerned,
// taken with TakeReplies. Not thread-safe: one owner (the actor's stepping thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "idl/core/environment_spec.h"
#include "idl/proto/pilot.pb.h"

namespace col::actors {

struct TakeoverConfig {
  // A pilot silent this long loses its watch, and control if it held it.
  std::chrono::milliseconds pilot_timeout{500};
  // Pilots watching one actor at most; more are refused.
  int max_watchers = 8;
};

class Takeover {
 public:
  using Clock = std::chrono::steady_clock;

  // The holder's newest action.
  struct Action {
    std::vector<float> values;  // action_dim values within the env's bounds
    uint64_t sequence = 0;      // PilotCommand.sequence
    uint64_t send_time_ns = 0;  // PilotCommand.send_time_ns
    bool fresh = false;         // not applied to a step yet
  };

  // `self` is the actor's address ("col-actor/0"), used in the messages.
  Takeover(std::string self, const EnvironmentSpec& spec, TakeoverConfig config);

  // Applies one command addressed to this actor, received at `now`.
  void Handle(const PilotCommand& command, Clock::time_point now);
  // Pilots silent for pilot_timeout at `now` stop watching; control goes back
  // to the policy if the holder is one of them.
  void Expire(Clock::time_point now);

  // The holder's newest action; null when the policy drives or the holder has
  // sent none yet (the policy then drives the step).
  const Action* action() const { return holder_ && action_ ? &*action_ : nullptr; }
  // A step took the holder's action: it is no longer fresh, the hold counts the
  // step, and control goes back to the policy once max_steps are done.
  void PilotStepped();

  bool watched() const { return !watchers_.empty(); }
  bool held() const { return holder_.has_value(); }
  // The pilot holding control ("" when the policy drives).
  const std::string& holder() const;
  std::vector<std::string> watchers() const;
  // Pilot-driven steps in the current hold.
  uint32_t hold_steps() const { return hold_steps_; }

  // Answers and news since the last call, oldest first.
  std::vector<PilotReply> TakeReplies();

  uint64_t takeovers() const { return takeovers_; }  // control taken, since start
  uint64_t refusals() const { return refusals_; }    // commands refused, since start
  uint64_t timeouts() const { return timeouts_; }    // holders that fell silent, since start
  uint64_t ignored() const { return ignored_; }      // commands ignored (no pilot, no kind)

 private:
  void Reply(const PilotCommand& c, bool accepted, std::string message);
  void News(const std::string& pilot, PilotCommandKind kind, std::string message);
  // Control back to the policy; `why` completes "control back to the policy: ...".
  void Release(const std::string& why);
  // Ok, or why the action is refused.
  std::optional<std::string> CheckAction(const PilotCommand& c) const;
  void SetAction(const PilotCommand& c);
  std::string HeldBy() const;

  const std::string self_;
  const EnvironmentSpec spec_;
  const TakeoverConfig config_;
  std::map<std::string, Clock::time_point> watchers_;  // pilot -> last heard
  std::optional<std::string> holder_;
  uint32_t max_steps_ = 0;  // of the current hold (0: none)
  uint32_t hold_steps_ = 0;
  std::optional<Action> action_;
  std::vector<PilotReply> replies_;
  uint64_t takeovers_ = 0;
  uint64_t refusals_ = 0;
  uint64_t timeouts_ = 0;
  uint64_t ignored_ = 0;
};

}  // namespace col::actors
