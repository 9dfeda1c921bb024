#include "learner/col/config.h"

#include <cmath>
#include <string>

#include "learner/nn/limits.h"

namespace col::learner {

Result<CoLConfig> VariantConfig(std::string_view variant) {
  CoLConfig c;
  c.variant = std::string(variant);
  if (variant == "col") return c;
  if (variant == "col-pt") {  // no pre-training
    c.pretrain_steps = 0;
    return c;
  }
  if (variant == "col-bc") {  // no behaviour cloning term
    c.lambda_bc = 0.0f;
    return c;
  }
  if (variant == "col-per") {  // one prioritized buffer, importance-weighted TD loss
    c.prioritized_replay = true;
    return c;
  }
  if (variant == "bc-ddpg") {  // BC pre-training, then DDPG losses on the uniform replay
    c.pretrain_loss = PhaseLoss::kBc;
    c.lambda_bc = 0.0f;
    c.expert_fraction = 0.0;
    return c;
  }
  if (variant == "ddpg") {  // the paper's DDPG baseline
    c.pretrain_steps = 0;
    c.pretrain_loss = PhaseLoss::kNone;
    c.lambda_bc = 0.0f;
    c.actor_hidden = {400, 300};
    c.critic_hidden = {400, 300};
    c.hidden_activation = nn::Activation::kRelu;
    c.batch_size = 64;
    c.actor_lr = 1e-4f;
    c.critic_lr = 1e-3f;
    c.expert_fraction = 0.0;
    return c;
  }
  if (variant == "bc") {  // supervised only: BC pre-training, no training-phase updates
    c.pretrain_loss = PhaseLoss::kBc;
    c.train_loss = PhaseLoss::kNone;
    return c;
  }
  if (variant == "dapg") {  // not of this family (learner/dapg): no CoL phase runs
    c.pretrain_steps = 0;
    c.pretrain_loss = PhaseLoss::kNone;
    c.expert_fraction = 0.0;
    return c;
  }
  return InvalidArgument("unknown variant '" + std::string(variant) +
                         "' (expected col, col-pt, col-bc, col-per, bc-ddpg, ddpg, bc or dapg)");
}

Status ValidateConfig(const CoLConfig& c) {
  const auto bad = [](const std::string& field, const std::string& why) {
    return InvalidArgument("learner config: " + field + " " + why);
  };
  for (auto [name, v] : {std::pair{"lambda_q1", c.lambda_q1},
                         {"lambda_bc", c.lambda_bc},
                         {"lambda_a", c.lambda_a},
                         {"lambda_l2q", c.lambda_l2q},
                         {"lambda_l2pi", c.lambda_l2pi},
                         {"reward_scale", c.reward_scale},
                         {"obs_clip", c.obs_clip}}) {
    if (!std::isfinite(v) || v < 0) return bad(name, "must be finite and >= 0");
  }
  for (auto [name, v] : {std::pair{"actor_lr", c.actor_lr},
                         {"critic_lr", c.critic_lr},
                         {"adam_epsilon", c.adam_epsilon}}) {
    if (!std::isfinite(v) || v <= 0) return bad(name, "must be > 0");
  }
  for (auto [name, v] : {std::pair{"adam_beta1", c.adam_beta1}, {"adam_beta2", c.adam_beta2}}) {
    if (!(v >= 0 && v < 1)) return bad(name, "must be in [0, 1)");
  }
  if (!(c.gamma >= 0 && c.gamma <= 1)) return bad("gamma", "must be in [0, 1]");
  if (!(c.tau > 0 && c.tau <= 1)) return bad("tau", "must be in (0, 1]");
  if (c.batch_size <= 0) return bad("batch_size", "must be > 0");
  if (c.pretrain_steps < 0) return bad("pretrain_steps", "must be >= 0");
  if (!(c.updates_per_env_step > 0)) return bad("updates_per_env_step", "must be > 0");
  if (!(c.expert_fraction >= 0 && c.expert_fraction <= 1)) {
    return bad("expert_fraction", "must be in [0, 1]");
  }
  if (c.threads <= 0) return bad("threads", "must be > 0");
  if (c.q_filter_after < 0) return bad("q_filter_after", "must be >= 0");
  for (auto [name, widths] :
       {std::pair{"actor_hidden", &c.actor_hidden}, {"critic_hidden", &c.critic_hidden}}) {
    for (int w : *widths) {
      if (w <= 0) return bad(name, "widths must be > 0");
      // Refused before anything is allocated: two layers this wide are ~1e9 weights.
      if (w > nn::kMaxHiddenWidth) {
        return bad(name, "widths must be <= " + std::to_string(nn::kMaxHiddenWidth) + " (got " +
                             std::to_string(w) + ")");
      }
    }
  }
  if (c.critic_action_join == CriticActionJoin::kAfterFirstHidden && c.critic_hidden.empty()) {
    return bad("critic_action_join", "after_first_hidden needs at least one critic hidden layer");
  }
  return Status::Ok();
}

const char* PhaseLossName(PhaseLoss loss) {
  switch (loss) {
    case PhaseLoss::kNone:
      return "none";
    case PhaseLoss::kBc:
      return "bc";
    case PhaseLoss::kActorCritic:
      return "actor_critic";
  }
  return "unknown";
}

const char* CriticActionJoinName(CriticActionJoin join) {
  return join == CriticActionJoin::kInput ? "input" : "after_first_hidden";
}

}  // namespace col::learner
