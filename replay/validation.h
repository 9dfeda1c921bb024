// Checks of everything that reaches the replay from the wire or a file: a
// chunk or demonstration that fails is rejected whole, with a Status naming the
// field and a short reason key the table counts in ReplayStats.rejected.
// Stateless functions: safe for concurrent use.
#pragma once

#include <string>

#include "idl/base/status.h"
#include "idl/proto/demos.pb.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/spec.pb.h"
#include "idl/proto/transitions.pb.h"

namespace col::replay {

// Reason keys (ReplayStats.rejected), set in *reason on failure:
//   env_name, obs_dim, action_dim         - the message's env spec differs from the replay's
//   num_steps                             - 0 or above the limit
//   obs_length, action_length, reward_length, next_obs_length, terminal_length,
//   truncated_length, step_policy_version_length - an array is not num_steps x dim long
//   non_finite                            - a NaN or infinity in obs/action/reward/next_obs
//   action_out_of_bounds                  - an action outside the env's bounds (+0.1 % of
//                                           the range: senders clip)
//   obs_implausible, reward_implausible   - |obs|, |next_obs| or |reward| above the env
//                                           spec's obs_abs_max / reward_abs_max (0: unchecked)
//   terminal_and_truncated                - a step flagged as both
//   priority_length, priority_value       - a priority update with mismatched or
//                                           negative / non-finite priorities

// Ok, or the first problem of `chunk` against `env`: name and dims compared with
// the chunk's own spec, values checked against `env`'s action bounds and
// plausibility bounds. REQUIRES: max_steps > 0.
Status ValidateChunk(const EnvSpec& env, const TransitionChunk& chunk, uint32_t max_steps,
                     std::string* reason);

// Same for one demonstrated episode (no env spec of its own).
Status ValidateDemoEpisode(const EnvSpec& env, const DemoEpisode& episode, uint32_t max_steps,
                           std::string* reason);

// Same for a run-time Demonstration (its env spec, then its episode).
Status ValidateDemonstration(const EnvSpec& env, const Demonstration& demo, uint32_t max_steps,
                             std::string* reason);

}  // namespace col::replay
