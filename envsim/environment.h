// The environment interface every task implements, and the registry that
// makes one by name. Environments hold no global state: two instances in one
// process never affect each other. An Environment is not thread-safe: one owner.
// The registry is a read-only table: MakeEnvironment and ListEnvironments are
// safe for concurrent use.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "idl/base/status.h"
#include "idl/proto/spec.pb.h"

namespace col::envsim {

// What an environment looks like from outside (Acme's EnvironmentSpec).
struct EnvironmentSpec {
  std::string name;                // registry name, e.g. "lunar-lander-continuous"
  int obs_dim = 0;                 // length of one observation
  int action_dim = 0;              // length of one action
  std::vector<float> action_low;   // per-dimension lower bound (action_dim values)
  std::vector<float> action_high;  // per-dimension upper bound (action_dim values)
  int max_episode_steps = 0;       // time limit: the step that reaches it is truncated

  EnvSpec ToProto() const;
  // Checks dims and bounds; InvalidArgument names the bad field.
  static Result<EnvironmentSpec> FromProto(const EnvSpec& proto);
  // Ok when `other` has the same name and dimensions; the error names the mismatch
  // ("obs dim 6, env lunar-lander-continuous expects 8").
  Status CheckCompatible(const EnvSpec& other) const;
};

// What one Step returned besides the observation.
struct StepResult {
  float reward = 0.0f;
  bool terminated = false;          // a terminal state: do not bootstrap
  bool truncated = false;           // the time limit ended the episode: bootstrap through it
  EndReason end = END_UNSPECIFIED;  // set when terminated or truncated
};

class Environment {
 public:
  virtual ~Environment() = default;

  virtual const EnvironmentSpec& spec() const = 0;

  // Starts a new episode seeded with `seed` (gym: env.seed(seed); env.reset()).
  // REQUIRES: obs.size() == spec().obs_dim. Writes the first observation.
  virtual void Reset(uint64_t seed, std::span<float> obs) = 0;

  // Applies `action` for one control step and writes the next observation.
  // Actions outside the bounds are clipped. REQUIRES: Reset was called, the
  // episode has not ended, action.size() == spec().action_dim,
  // obs.size() == spec().obs_dim.
  virtual StepResult Step(std::span<const float> action, std::span<float> obs) = 0;
};

// "landed", "crashed", "out_of_bounds", "time_limit", "unstable", "aborted" or
// "unspecified": the names CSV files and logs use.
const char* EndReasonName(EndReason end);

// Makes an environment by registry name or gym alias ("LunarLanderContinuous-v2").
// NotFound lists the known names.
Result<std::unique_ptr<Environment>> MakeEnvironment(const std::string& name);

// Specs of every registered environment (canonical names only).
std::vector<EnvironmentSpec> ListEnvironments();

}  // namespace col::envsim
