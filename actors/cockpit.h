// Cockpit: where a remote pilot sits in an actor. EnvironmentLoop asks it,
// before the actor's env slot 0 steps, whether a pilot drives the step, and
// shows it every step of slot 0 afterwards (to stream it to the pilots
// watching). The DDS implementation is PilotSeat (actors/pilot_seat.h); unit
// tests use fakes. Called from the loop's owner thread only.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "actors/adder.h"

namespace col::actors {

// One step of slot 0 as the cockpit sees it.
struct CockpitStep {
  uint64_t episode_id = 0;
  uint64_t seed = 0;          // the episode's env seed
  uint32_t index = 0;         // the step's index within its episode
  double episode_return = 0;  // rewards so far, this step's included
  bool by_pilot = false;      // PilotAction drove it
  const Step* step = nullptr;
};

class Cockpit {
 public:
  virtual ~Cockpit() = default;
  // Before slot 0 steps on `obs`: true when a pilot drives this step, with the
  // pilot's action in `action` (within the env's bounds); false leaves `action`
  // to the policy.
  virtual bool PilotAction(std::span<const float> obs, std::span<float> action) = 0;
  // The pilot whose action PilotAction returned (for the expert buffer's source).
  virtual const std::string& pilot() const = 0;
  // After slot 0 stepped.
  virtual void Stepped(const CockpitStep& step) = 0;
};

}  // namespace col::actors
