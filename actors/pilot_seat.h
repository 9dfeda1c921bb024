// PilotSeat: the Cockpit of a col-actor over DDS. It reads col/pilot_commands
// addressed to the actor, keeps the Takeover rules, and while any pilot
// watches streams every step of env slot 0 on col/actor_live (with the answers
// to the pilots' commands) and paces the actor in real time:
//   - watched, policy driving: one step per period (1 / steps_per_second);
//   - a pilot holding control: the pilot's actions clock the steps. A fresh
//     action is applied at once, but never sooner than half a period after the
//     previous step; without one, the step comes hold_wait_periods after the
//     previous one with the pilot's last action. The clock sits where the input
//     is sampled (the pilot's frame loop), so an input waits for no second clock;
//   - nobody watching: no pacing, full speed.
// Not thread-safe: one owner (the actor's stepping thread). Destroy before the
// Participant.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "actors/cockpit.h"
#include "actors/takeover.h"
#include "idl/base/log.h"
#include "idl/base/status.h"
#include "idl/core/environment_spec.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/writer.h"
#include "idl/proto/pilot.pb.h"

namespace col::actors {

struct PilotSeatConfig {
  TakeoverConfig takeover;  // timeout of a silent pilot, most watchers
  // Real-time pace while watched, steps per second; 0: the env's own
  // (EnvironmentSpec::steps_per_second), or 50 if it has none.
  double steps_per_second = 0;
  // While a pilot holds control and sends no fresh action, the next step comes
  // this many periods after the previous one (with the pilot's last action).
  double hold_wait_periods = 1.5;
};

class PilotSeat : public Cockpit {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::chrono::milliseconds kIdlePollPeriod{5};

  // Opens col/pilot_commands and col/actor_live on `participant` (which
  // outlives the seat) for the actor `actor_id` acting in `spec`.
  static Result<std::unique_ptr<PilotSeat>> Create(dds::Participant& participant, uint32_t actor_id,
                                                   const EnvironmentSpec& spec,
                                                   const PilotSeatConfig& config);
  PilotSeat(const PilotSeat&) = delete;
  PilotSeat& operator=(const PilotSeat&) = delete;

  // Takes the commands waiting, expires silent pilots, sends the answers (while
  // nobody watches, at most every kIdlePollPeriod). Never blocks.
  Status Poll();
  // Returns when the next step is due (the pacing above), handling commands
  // meanwhile; at once when nobody watches (as of the last Poll).
  Status WaitForStep();

  // Cockpit.
  bool PilotAction(std::span<const float> obs, std::span<float> action) override;
  const std::string& pilot() const override { return takeover_.holder(); }
  void Stepped(const CockpitStep& step) override;

  const Takeover& takeover() const { return takeover_; }
  double steps_per_second() const { return steps_per_second_; }
  // Send-to-apply latencies of the pilot actions applied since start, ms.
  const std::vector<double>& latencies_ms() const { return latencies_ms_; }

 private:
  PilotSeat(dds::Reader<PilotCommand> commands, dds::Writer<ActorLive> live, uint32_t actor_id,
            const EnvironmentSpec& spec, const PilotSeatConfig& config);
  void HandleAll(const std::vector<PilotCommand>& commands);
  // Logs and sends the pending answers (with `step`, when given); a failed
  // write is logged (once a minute), not returned.
  void Publish(const LiveStep* step);

  std::optional<dds::Reader<PilotCommand>> commands_;
  std::optional<dds::Writer<ActorLive>> live_;
  const uint32_t actor_id_;
  const std::string address_;
  const EnvSpec spec_proto_;
  const PilotSeatConfig config_;
  const double steps_per_second_;
  const Clock::duration period_;
  Takeover takeover_;
  Clock::time_point last_step_;
  Clock::time_point last_poll_;
  // The pilot action applied in the step being taken (PilotAction -> Stepped).
  uint64_t applied_sequence_ = 0, applied_send_ns_ = 0, applied_ns_ = 0;
  std::vector<double> latencies_ms_;
  bool was_watched_ = false;
  EveryPeriod send_log_;
};

}  // namespace col::actors
