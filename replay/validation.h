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
//   action_out_of_bounds                  - an action outside the env's bounds, widened by
//                                           a tolerance (a fraction of the range, below)
//   obs_implausible, reward_implausible   - |obs|, |next_obs| or |reward| above the env
//                                           spec's obs_abs_max / reward_abs_max (0: unchecked)
//   terminal_and_truncated                - a step flagged as both
//   priority_length, priority_value       - a priority update with mismatched or
//                                           negative / non-finite priorities

// Tolerances of the action-bounds check, as a fraction of each dim's range.
// Actors of deterministic policies, pilots and demo files clip their actions,
// so only a broken or hostile sender misses the bounds by more than rounding.
inline constexpr float kClippedActionTolerance = 1e-3f;
// A Gaussian policy's samples (DAPG, on-policy through the `queue` selector)
// are stored unclipped so that the learner's log-likelihood is of the action
// drawn (the environment clips): within 10 ranges of the bounds, which a
// sample of std <= 1 leaves only with odds below 1e-20; 1e9 is still refused.
inline constexpr float kPolicySampleTolerance = 10.0f;

// Ok, or the first problem of `chunk` against `env`: name and dims compared with
// the chunk's own spec, values checked against `env`'s action bounds (widened
// by `action_tolerance` of the range) and plausibility bounds.
// REQUIRES: max_steps > 0, action_tolerance >= 0.
Status ValidateChunk(const EnvSpec& env, const TransitionChunk& chunk, uint32_t max_steps,
                     float action_tolerance, std::string* reason);

// Same for one demonstrated episode (no env spec of its own).
Status ValidateDemoEpisode(const EnvSpec& env, const DemoEpisode& episode, uint32_t max_steps,
                           std::string* reason);

// Same for a run-time Demonstration (its env spec, then its episode).
Status ValidateDemonstration(const EnvSpec& env, const Demonstration& demo, uint32_t max_steps,
                             std::string* reason);

}  // namespace col::replay
