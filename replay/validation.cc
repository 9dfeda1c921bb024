#include "replay/validation.h"

#include <cmath>
#include <limits>

namespace col::replay {

namespace {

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

// The arrays TransitionChunk and DemoEpisode share.
template <typename Msg>
Status CheckSteps(const EnvSpec& env, const Msg& m, uint32_t max_steps, const std::string& what,
                  std::string* reason) {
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
                     std::string* reason) {
  const std::string what = "chunk of actor " + std::to_string(c.actor_id()) + " sequence " +
                           std::to_string(c.sequence());
  COL_RETURN_IF_ERROR(CheckEnv(env, c.env(), what, reason));
  COL_RETURN_IF_ERROR(CheckSteps(env, c, max_steps, what, reason));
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
  return CheckSteps(env, e, max_steps, "demo episode seed " + std::to_string(e.seed()), reason);
}

Status ValidateDemonstration(const EnvSpec& env, const Demonstration& d, uint32_t max_steps,
                             std::string* reason) {
  const std::string what = "demonstration from '" + d.source() + "'";
  COL_RETURN_IF_ERROR(CheckEnv(env, d.env(), what, reason));
  return CheckSteps(env, d.episode(), max_steps, what, reason);
}

}  // namespace col::replay
