#include "idl/core/environment_spec.h"

#include <cmath>
#include <string>
#include <utility>

namespace col {

EnvSpec EnvironmentSpec::ToProto() const {
  EnvSpec p;
  p.set_name(name);
  p.set_obs_dim(static_cast<uint32_t>(obs_dim));
  p.set_action_dim(static_cast<uint32_t>(action_dim));
  for (float v : action_low) p.add_action_low(v);
  for (float v : action_high) p.add_action_high(v);
  p.set_max_episode_steps(static_cast<uint32_t>(max_episode_steps));
  p.set_obs_abs_max(obs_abs_max);
  p.set_reward_abs_max(reward_abs_max);
  return p;
}

Result<EnvironmentSpec> EnvironmentSpec::FromProto(const EnvSpec& p) {
  if (p.name().empty()) return InvalidArgument("env spec: name is empty");
  if (p.obs_dim() == 0 || p.obs_dim() > 4096) {
    return InvalidArgument("env spec " + p.name() + ": obs_dim " + std::to_string(p.obs_dim()) +
                           " is outside 1..4096");
  }
  if (p.action_dim() == 0 || p.action_dim() > 256) {
    return InvalidArgument("env spec " + p.name() + ": action_dim " +
                           std::to_string(p.action_dim()) + " is outside 1..256");
  }
  if (p.action_low_size() != static_cast<int>(p.action_dim()) ||
      p.action_high_size() != static_cast<int>(p.action_dim())) {
    return InvalidArgument("env spec " + p.name() + ": action bounds have " +
                           std::to_string(p.action_low_size()) + "/" +
                           std::to_string(p.action_high_size()) + " values, action_dim is " +
                           std::to_string(p.action_dim()));
  }
  EnvironmentSpec s;
  s.name = p.name();
  s.obs_dim = static_cast<int>(p.obs_dim());
  s.action_dim = static_cast<int>(p.action_dim());
  for (int i = 0; i < s.action_dim; ++i) {
    const float lo = p.action_low(i), hi = p.action_high(i);
    if (!std::isfinite(lo) || !std::isfinite(hi) || lo >= hi) {
      return InvalidArgument("env spec " + p.name() + ": action bound " + std::to_string(i) +
                             " is not a finite low < high");
    }
    s.action_low.push_back(lo);
    s.action_high.push_back(hi);
  }
  s.max_episode_steps = static_cast<int>(p.max_episode_steps());
  for (const auto& [bound, field] : {std::pair{p.obs_abs_max(), "obs_abs_max"},
                                     std::pair{p.reward_abs_max(), "reward_abs_max"}}) {
    if (!std::isfinite(bound) || bound < 0.0f) {
      return InvalidArgument("env spec " + p.name() + ": " + field + " " + std::to_string(bound) +
                             " must be finite and >= 0 (0 = not checked)");
    }
  }
  s.obs_abs_max = p.obs_abs_max();
  s.reward_abs_max = p.reward_abs_max();
  return s;
}

Status EnvironmentSpec::CheckCompatible(const EnvSpec& other) const {
  if (other.name() != name) {
    return FailedPrecondition("env '" + other.name() + "', expected '" + name + "'");
  }
  if (static_cast<int>(other.obs_dim()) != obs_dim) {
    return FailedPrecondition("obs dim " + std::to_string(other.obs_dim()) + ", env " + name +
                              " expects " + std::to_string(obs_dim));
  }
  if (static_cast<int>(other.action_dim()) != action_dim) {
    return FailedPrecondition("action dim " + std::to_string(other.action_dim()) + ", env " + name +
                              " expects " + std::to_string(action_dim));
  }
  return Status::Ok();
}

}  // namespace col
