#include "learner/train/train_config.h"

#include <cmath>

namespace col::learner {

bool IsDapg(const TrainConfig& c) { return c.learner.variant == "dapg"; }

bool UsesDemonstrations(const TrainConfig& c) {
  if (IsDapg(c)) return c.dapg.bc_epochs > 0 || c.dapg.lambda0 > 0;
  return c.learner.pretrain_steps > 0 || c.learner.expert_fraction > 0.0;
}

std::string ReplaySelectorFor(const TrainConfig& c) {
  if (!c.selector.empty()) return c.selector;
  if (IsDapg(c)) return "queue";
  if (c.learner.prioritized_replay) return "prioritized";
  if (c.learner.expert_fraction > 0.0) return "fixed_ratio";
  return "uniform";
}

Status ValidateTrainConfig(const TrainConfig& c) {
  COL_RETURN_IF_ERROR(ValidateConfig(c.learner));
  if (c.out.empty()) return InvalidArgument("out: a run folder is required (--out DIR)");
  if (c.env_steps < 0) return InvalidArgument("env_steps: must be >= 0");
  if (c.num_envs < 1 || c.num_envs > 1024) return InvalidArgument("num_envs: must be 1..1024");
  if (c.noise != "gaussian" && c.noise != "ou" && c.noise != "none" && c.noise != "policy") {
    return InvalidArgument("noise: '" + c.noise + "' is not one of gaussian, ou, none, policy");
  }
  if (IsDapg(c)) {
    COL_RETURN_IF_ERROR(ValidateDapgConfig(c.dapg));
    if (c.noise != "policy") {
      return InvalidArgument(
          "noise: variant dapg acts with its own Gaussian policy: 'policy', not '" + c.noise + "'");
    }
    if (c.num_envs != 1) {
      return InvalidArgument(
          "num_envs: variant dapg steps one environment (its batches are whole trajectories in "
          "order)");
    }
    if (c.selector != "" && c.selector != "queue") {
      return InvalidArgument("selector: variant dapg trains on-policy through 'queue', not '" +
                             c.selector + "'");
    }
  } else if (c.noise == "policy") {
    return InvalidArgument("noise: 'policy' is the Gaussian policy of variant dapg only");
  }
  if (!std::isfinite(c.noise_sigma) || c.noise_sigma < 0) {
    return InvalidArgument("noise_sigma: must be >= 0");
  }
  if (!(c.ou_theta > 0)) return InvalidArgument("ou_theta: must be > 0");
  if (c.env_steps_per_cycle < 1) return InvalidArgument("env_steps_per_cycle: must be >= 1");
  if (c.agent_capacity < 1) return InvalidArgument("agent_capacity: must be >= 1");
  if (c.min_replay_size < 1) return InvalidArgument("min_replay_size: must be >= 1");
  if (c.eval_episodes < 1) return InvalidArgument("eval_episodes: must be >= 1");
  if (c.eval_every < 0 || c.log_every < 0 || c.checkpoint_every < 0) {
    return InvalidArgument("eval_every, log_every, checkpoint_every: must be >= 0");
  }
  return Status::Ok();
}

}  // namespace col::learner
