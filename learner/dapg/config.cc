#include "learner/dapg/config.h"

#include <cmath>
#include <string>

#include "learner/nn/limits.h"

namespace col::learner {

Status ValidateDapgConfig(const DapgConfig& c) {
  const auto bad = [](const std::string& field, const std::string& why) {
    return InvalidArgument("dapg_" + field + ": " + why);
  };
  for (auto [name, widths] :
       {std::pair{"policy_hidden", &c.policy_hidden}, {"baseline_hidden", &c.baseline_hidden}}) {
    for (int w : *widths) {
      if (w <= 0) return bad(name, "widths must be > 0");
      if (w > nn::kMaxHiddenWidth) {
        return bad(name, "widths must be <= " + std::to_string(nn::kMaxHiddenWidth) + " (got " +
                             std::to_string(w) + ")");
      }
    }
  }
  if (!std::isfinite(c.init_log_std)) return bad("init_log_std", "must be finite");
  if (!std::isfinite(c.min_log_std) || c.min_log_std > c.init_log_std) {
    return bad("min_log_std", "must be finite and <= dapg_init_log_std");
  }
  if (c.trajectories_per_iteration < 1) return bad("trajectories_per_iteration", "must be >= 1");
  if (!(c.delta > 0 && std::isfinite(c.delta))) return bad("delta", "must be > 0");
  if (c.cg_iterations < 1) return bad("cg_iterations", "must be >= 1");
  if (!(c.cg_damping >= 0 && std::isfinite(c.cg_damping))) return bad("cg_damping", "must be >= 0");
  if (!(c.gamma >= 0 && c.gamma <= 1)) return bad("gamma", "must be in [0, 1]");
  if (!(c.gae_lambda >= 0 && c.gae_lambda <= 1)) return bad("gae_lambda", "must be in [0, 1]");
  if (!(c.lambda0 >= 0 && std::isfinite(c.lambda0))) return bad("lambda0", "must be >= 0");
  if (!(c.lambda1 >= 0 && c.lambda1 <= 1)) return bad("lambda1", "must be in [0, 1]");
  if (c.bc_epochs < 0) return bad("bc_epochs", "must be >= 0");
  if (c.bc_batch_size < 1) return bad("bc_batch_size", "must be >= 1");
  for (auto [name, lr] : {std::pair{"bc_lr", c.bc_lr}, {"baseline_lr", c.baseline_lr}}) {
    if (!(lr > 0 && std::isfinite(lr))) return bad(name, "must be > 0");
  }
  if (c.baseline_epochs < 0) return bad("baseline_epochs", "must be >= 0");
  if (c.baseline_batch_size < 1) return bad("baseline_batch_size", "must be >= 1");
  return Status::Ok();
}

}  // namespace col::learner
