// EnvironmentSpec (Acme's name): what an environment looks like from outside,
// the vocabulary every role shares (envsim makes it, the replay checks chunks
// against it, the learner sizes its networks by it, actors act in it). A plain
// value: not thread-safe to mutate concurrently.
#pragma once

#include <string>
#include <vector>

#include "idl/base/status.h"
#include "idl/proto/spec.pb.h"

namespace col {

// What an environment looks like from outside (Acme's EnvironmentSpec).
struct EnvironmentSpec {
  std::string name;                // registry name, e.g. "lunar-lander-continuous"
  int obs_dim = 0;                 // length of one observation
  int action_dim = 0;              // length of one action
  std::vector<float> action_low;   // per-dimension lower bound (action_dim values)
  std::vector<float> action_high;  // per-dimension upper bound (action_dim values)
  int max_episode_steps = 0;       // time limit: the step that reaches it is truncated
  // Real-time control rate, steps per second: the pace at which a person watches
  // or flies it (lander 50, quadrotor 10). 0 = not known (a spec read from the
  // wire: EnvSpec does not carry it).
  double steps_per_second = 0.0;
  // Plausibility bounds the replay checks every transition against, well above
  // anything the environment produces (tests/envsim/plausibility_test.cc runs
  // random and expert policies against them with a 10x margin): |obs| per
  // component and |reward| per step. 0 = not checked.
  float obs_abs_max = 0.0f;
  float reward_abs_max = 0.0f;

  EnvSpec ToProto() const;
  // Checks dims and bounds; InvalidArgument names the bad field.
  static Result<EnvironmentSpec> FromProto(const EnvSpec& proto);
  // Ok when `other` has the same name and dimensions; the error names the mismatch
  // ("obs dim 6, env lunar-lander-continuous expects 8").
  Status CheckCompatible(const EnvSpec& other) const;
};

}  // namespace col
