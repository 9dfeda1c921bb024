#include "replay/validation.h"

#include <cmath>
#include <limits>

namespace col::replay {

namespace {

// Slack of the action bounds, as a fraction of each dimension's range.

Status Reject(std::string* reason, const char* key, std::string message) {
  *reason = key;
  return InvalidArgument(std::move(message));
}

Status CheckEnv(const EnvSpec& env, const EnvSpec& got, const std::string& what,
                std::string* reason) {
  if (got.name() != env.name()) {
    return Reject(reason, "env_name",
                  what + ": env '" + got.name() + "', this replay serves '" + env.name() + "'");
  }
  if (got.obs_dim() != env.obs_dim()) {
    return Reject(reason, "obs_dim",
                  what + ": obs_dim " + std::to_string(got.obs_dim()) + ", env " + env.name() +
                      " expects " + std::to_string(env.obs_dim()));
  }
  if (got.action_dim() != env.action_dim()) {
    return Reject(reason, "action_dim",
                  what + ": action_dim " + std::to_string(got.action_dim()) + ", env " +
                      env.name() + " expects " + std::to_string(env.action_dim()));
  }
  return Status::Ok();
}

template <typename Field>
Status CheckLength(const Field& field, uint64_t expected, const char* key, const char* name,
                   const std::string& what, std::string* reason) {
  if (static_cast<uint64_t>(field.size()) != expected) {
    return Reject(reason, key,
                  what + ": " + name + " has " + std::to_string(field.size()) +
                      " values, expected " + std::to_string(expected));
  }
  return Status::Ok();
}

template <typename Field>
Status CheckFinite(const Field& field, int dim, const char* name, const std::string& what,
                   std::string* reason) {
  const float* p = field.data();
  const int n = field.size();
  // A branch-free pass first (vectorisable); the slow search only on failure.
  bool all_finite = true;
  for (int i = 0; i < n; ++i) all_finite &= std::fabs(p[i]) <= std::numeric_limits<float>::max();
  if (all_finite) return Status::Ok();
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) {
      return Reject(reason, "non_finite",
                    what + ": " + name + " of step " + std::to_string(i / dim) + " [" +
                        std::to_string(i % dim) + "] is " + std::to_string(p[i]));
    }
  }
  return Status::Ok();
}

// |values| <= bound everywhere (bound 0: not checked). Runs after CheckFinite.
template <typename Field>
Status CheckMagnitude(const EnvSpec& env, const Field& field, int dim, float bound, const char* key,
                      const char* name, const std::string& what, std::string* reason) {
  if (bound <= 0.0f) return Status::Ok();
  const float* p = field.data();
  const int n = field.size();
  bool plausible = true;
  for (int i = 0; i < n; ++i) plausible &= std::fabs(p[i]) <= bound;
  if (plausible) return Status::Ok();
  for (int i = 0; i < n; ++i) {
    if (std::fabs(p[i]) > bound) {
      return Reject(reason, key,
                    what + ": " + name + " of step " + std::to_string(i / dim) + " [" +
                        std::to_string(i % dim) + "] is " + std::to_string(p[i]) +
                        ", beyond the plausible +-" + std::to_string(bound) + " of env " +
                        env.name());
    }
  }
  return Status::Ok();
}

// Every action inside the env's bounds, widened by `tolerance` of the range.
template <typename Field>
Status CheckActionBounds(const EnvSpec& env, const Field& action, float tolerance,
                         const std::string& what, std::string* reason) {
  const int dim = static_cast<int>(env.action_dim());
  if (env.action_low_size() != dim || env.action_high_size() != dim) return Status::Ok();
  const float* p = action.data();
  const int n = action.size();
  for (int i = 0; i < n; ++i) {
    const int k = i % dim;
    const float lo = env.action_low(k), hi = env.action_high(k);
    const float slack = tolerance * (hi - lo);
    if (p[i] < lo - slack || p[i] > hi + slack) {
      return Reject(reason, "action_out_of_bounds",
                    what + ": action of step " + std::to_string(i / dim) + " [" +
                        std::to_string(k) + "] is " + std::to_string(p[i]) + ", outside [" +
                        std::to_string(lo) + ", " + std::to_string(hi) + "] of env " + env.name());
    }
  }
  return Status::Ok();
}

// The arrays TransitionChunk and DemoEpisode share.
template <typename Msg>
Status CheckSteps(const EnvSpec& env, const Msg& m, uint32_t max_steps, float action_tolerance,
                  const std::string& what, std::string* reason) {
  const uint64_t n = m.num_steps();
  if (n == 0 || n > max_steps) {
    return Reject(
        reason, "num_steps",
        what + ": num_steps " + std::to_string(n) + " is outside 1.." + std::to_string(max_steps));
  }
  const uint64_t od = env.obs_dim(), ad = env.action_dim();
  COL_RETURN_IF_ERROR(CheckLength(m.obs(), n * od, "obs_length", "obs", what, reason));
  COL_RETURN_IF_ERROR(CheckLength(m.action(), n * ad, "action_length", "action", what, reason));
  COL_RETURN_IF_ERROR(CheckLength(m.reward(), n, "reward_length", "reward", what, reason));
  COL_RETURN_IF_ERROR(
      CheckLength(m.next_obs(), n * od, "next_obs_length", "next_obs", what, reason));
  COL_RETURN_IF_ERROR(CheckLength(m.terminal(), n, "terminal_length", "terminal", what, reason));
  COL_RETURN_IF_ERROR(CheckLength(m.truncated(), n, "truncated_length", "truncated", what, reason));
  COL_RETURN_IF_ERROR(CheckFinite(m.obs(), static_cast<int>(od), "obs", what, reason));
  COL_RETURN_IF_ERROR(CheckFinite(m.action(), static_cast<int>(ad), "action", what, reason));
  COL_RETURN_IF_ERROR(CheckFinite(m.reward(), 1, "reward", what, reason));
  COL_RETURN_IF_ERROR(CheckFinite(m.next_obs(), static_cast<int>(od), "next_obs", what, reason));
  COL_RETURN_IF_ERROR(CheckActionBounds(env, m.action(), action_tolerance, what, reason));
  const float obs_max = env.obs_abs_max(), reward_max = env.reward_abs_max();
  COL_RETURN_IF_ERROR(CheckMagnitude(env, m.obs(), static_cast<int>(od), obs_max, "obs_implausible",
                                     "obs", what, reason));
  COL_RETURN_IF_ERROR(CheckMagnitude(env, m.next_obs(), static_cast<int>(od), obs_max,
                                     "obs_implausible", "next_obs", what, reason));
  COL_RETURN_IF_ERROR(
      CheckMagnitude(env, m.reward(), 1, reward_max, "reward_implausible", "reward", what, reason));
  for (uint64_t i = 0; i < n; ++i) {
    if (m.terminal(static_cast<int>(i)) && m.truncated(static_cast<int>(i))) {
      return Reject(reason, "terminal_and_truncated",
                    what + ": step " + std::to_string(i) + " is both terminal and truncated");
    }
  }
  return Status::Ok();
}

}  // namespace

Status ValidateChunk(const EnvSpec& env, const TransitionChunk& c, uint32_t max_steps,
                     float action_tolerance, std::string* reason) {
  const std::string what = "chunk of actor " + std::to_string(c.actor_id()) + " sequence " +
                           std::to_string(c.sequence());
  COL_RETURN_IF_ERROR(CheckEnv(env, c.env(), what, reason));
  COL_RETURN_IF_ERROR(CheckSteps(env, c, max_steps, action_tolerance, what, reason));
  if (c.step_policy_version_size() != 0 &&
      c.step_policy_version_size() != static_cast<int>(c.num_steps())) {
    return Reject(reason, "step_policy_version_length",
                  what + ": step_policy_version has " +
                      std::to_string(c.step_policy_version_size()) + " values, expected 0 or " +
                      std::to_string(c.num_steps()));
  }
  return Status::Ok();
}

Status ValidateDemoEpisode(const EnvSpec& env, const DemoEpisode& e, uint32_t max_steps,
                           std::string* reason) {
  return CheckSteps(env, e, max_steps, kClippedActionTolerance,
                    "demo episode seed " + std::to_string(e.seed()), reason);
}

Status ValidateDemonstration(const EnvSpec& env, const Demonstration& d, uint32_t max_steps,
                             std::string* reason) {
  const std::string what = "demonstration from '" + d.source() + "'";
  COL_RETURN_IF_ERROR(CheckEnv(env, d.env(), what, reason));
  return CheckSteps(env, d.episode(), max_steps, kClippedActionTolerance, what, reason);
}

}  // namespace col::replay
