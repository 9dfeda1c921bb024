// LiveReplica: the pilot's own copy of a watched actor's environment, so a
// window can draw the actor's real state with envsim/render (the stream carries
// observations, not the simulator's state). The environments are deterministic:
// reset with the episode's seed (LiveStep.seed) and stepped with the actions the
// stream reports, in order, the replica is where the actor's environment is, and
// every streamed next observation is checked against the replica's. It can only
// start at an episode's first step: a pilot that joins mid-episode draws from
// the next episode on. A missed step loses sync until the next episode; a
// replica whose observation (or end) differs from the streamed one is marked
// diverged (and still drawn) until the next episode. Not thread-safe: one owner.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "envsim/environment.h"
#include "idl/base/status.h"
#include "idl/proto/pilot.pb.h"

namespace col::pilot {

class LiveReplica {
 public:
  // What one streamed step did to the replica.
  enum class Event {
    kStepped,           // stepped in lockstep, observation as streamed
    kEpisodeStarted,    // reset for a new episode (its first step), in lockstep
    kWaiting,           // not in sync (joined mid-episode, or after a lost step); nothing drawn
    kJoinedMidEpisode,  // the first step seen is not an episode's first: wait for the next
    kLostStep,          // a step is missing from the stream: out of sync until the next episode
    kDiverged,  // the replica's observation differs from the streamed one (first time this episode)
  };

  // NotFound for an environment this process cannot make.
  static Result<std::unique_ptr<LiveReplica>> Create(const std::string& env_name);

  // Applies one streamed step.
  Event Observe(const LiveStep& step);

  // The replica holds a state of the actor's current episode (it may have diverged).
  bool drawable() const { return synced_; }
  // This episode's replica differs from the stream (by max_error() at most so far).
  bool diverged() const { return diverged_; }
  double max_error() const { return max_error_; }
  // REQUIRES: drawable().
  const envsim::Environment& env() const { return *env_; }
  // Episode of the last step applied or seen.
  uint64_t episode_id() const { return episode_id_; }
  // Index of the last step seen within its episode.
  uint32_t step() const { return step_; }

  // Largest |difference| between a replica and a streamed observation value
  // still counted as equal (the same build steps bit for bit; this allows an
  // actor built with other floating-point flags).
  static constexpr double kTolerance = 1e-4;

 private:
  explicit LiveReplica(std::unique_ptr<envsim::Environment> env);
  // Compares `replica` with `streamed`; marks the episode diverged when they differ.
  bool Check(const std::vector<float>& replica,
             const google::protobuf::RepeatedField<float>& streamed);

  std::unique_ptr<envsim::Environment> env_;
  std::vector<float> obs_;
  bool seen_any_ = false;
  bool synced_ = false;
  bool ended_ = false;  // the replica's episode ended (terminal or time limit)
  bool diverged_ = false;
  double max_error_ = 0;
  uint64_t episode_id_ = 0;
  uint32_t step_ = 0;
};

}  // namespace col::pilot
