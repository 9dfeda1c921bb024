// InterventionAdder packs the steps a pilot drove (human interventions) into
// Demonstrations for the replay's expert buffer: the pilot's counterpart of
// ChunkAdder. One segment is open at a time (a pilot flies one environment, the
// actor's slot 0); it is sent when the pilot's run of steps ends (control back
// to the policy, the episode ends) or it holds segment_steps steps, so the
// learner samples a long intervention while it is still being flown.
// Every transition is one step (obs, action, reward, next_obs, flags): a
// segment boundary cuts no transition. Not thread-safe: one owner (the actor's
// stepping thread).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "actors/adder.h"
#include "idl/base/status.h"
#include "idl/core/environment_spec.h"
#include "idl/proto/replay.pb.h"

namespace col::actors {

struct InterventionAdderConfig {
  // A segment is sent when it holds this many steps (50: one second of the lander).
  int segment_steps = 50;
  // Stamped on every segment (Demonstration.incarnation), as AdderConfig's.
  uint64_t incarnation = 0;
};

class InterventionAdder {
 public:
  using Sink = std::function<Status(Demonstration&&)>;

  InterventionAdder(uint32_t actor_id, const EnvironmentSpec& spec, InterventionAdderConfig config,
                    Sink sink);
  InterventionAdder(const InterventionAdder&) = delete;
  InterventionAdder& operator=(const InterventionAdder&) = delete;

  // Appends step `index` of episode `episode_id`, driven by pilot `pilot`. A
  // step that does not continue the open segment (another episode, a gap, a
  // different pilot) sends the open one first. The segment is sent when it is
  // full or the step ends the episode. Returns the sink's error.
  Status Add(uint64_t episode_id, uint32_t index, const Step& step, const std::string& pilot);
  // Sends the open segment (control went back to the policy; shutdown).
  Status Flush();

  // Steps added so far: sent, or waiting in the open segment.
  uint64_t steps_added() const { return steps_added_; }
  uint64_t steps_sent() const { return steps_sent_; }
  uint64_t segments_sent() const { return segments_sent_; }

 private:
  Status Send();

  const uint32_t actor_id_;
  const EnvironmentSpec spec_;
  const EnvSpec spec_proto_;
  const InterventionAdderConfig config_;
  Sink sink_;
  Demonstration open_;
  bool active_ = false;
  uint32_t next_index_ = 0;  // the index that continues the open segment
  double return_ = 0.0;      // the open segment's sum of rewards
  uint64_t steps_added_ = 0;
  uint64_t steps_sent_ = 0;
  uint64_t segments_sent_ = 0;
};

}  // namespace col::actors
