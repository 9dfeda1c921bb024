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
#include "idl/core/environment_spec.h"
#include "idl/proto/spec.pb.h"

namespace col::envsim {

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
// NotFound lists the known names; FailedPrecondition for an external name
// (envsim/external_spec.h): that environment steps outside col (col.RemoteActor).
Result<std::unique_ptr<Environment>> MakeEnvironment(const std::string& name);

// The spec of a registered environment (by name or gym alias) or of an external
// one (the spec its name carries): what col-replay and col-learner size and check
// by. NotFound lists the known names; InvalidArgument for a bad external name.
Result<EnvironmentSpec> EnvironmentSpecFor(const std::string& name);

// Specs of every registered environment (canonical names only).
std::vector<EnvironmentSpec> ListEnvironments();

}  // namespace col::envsim
