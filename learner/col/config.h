// Configuration of the CoL family of actor-critic learners (CoL, CoL-PT,
// CoL-BC, CoL+PER, BC+DDPG, DDPG, BC): one struct, with the paper's appendix
// (Table 2) and the authors' code as defaults. A plain value: thread-safe to
// read concurrently.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "idl/base/status.h"
#include "learner/nn/activation.h"

namespace col::learner {

// What one gradient step of a phase optimises.
enum class PhaseLoss {
  kNone,         // no gradient steps in this phase
  kBc,           // actor only: BC + L2pi (lambda_a and lambda_q1 ignored, BC weight 1)
  kActorCritic,  // critic: lambda_q1 Q1 + L2Q; actor: lambda_a A + lambda_bc BC + L2pi
};

// Where the critic's action input joins the network.
enum class CriticActionJoin {
  kInput,             // Q([s, a]), as the PyTorch peer and most DDPG code
  kAfterFirstHidden,  // Q([h1(s), a]), the authors' code (stable-baselines DDPG)
};

struct CoLConfig {
  // Variant name, for logs and checkpoints ("col", "col-pt", "col-bc", "col-per",
  // "bc-ddpg", "ddpg", "bc").
  std::string variant = "col";

  // Loss weights (appendix Table 2).
  float lambda_q1 = 1.0f;     // 1-step TD loss of the critic
  float lambda_bc = 1.0f;     // behaviour cloning on expert samples
  float lambda_a = 1.0f;      // actor loss -Q(s, pi(s))
  float lambda_l2q = 1e-5f;   // L2 on critic weight matrices: lambda * sum W^2 / 2
  float lambda_l2pi = 1e-5f;  // L2 on actor weight matrices: lambda * sum W^2 / 2

  // Optimisation.
  int batch_size = 512;        // transitions per gradient step
  float actor_lr = 1e-3f;      // Adam learning rate of the actor
  float critic_lr = 1e-4f;     // Adam learning rate of the critic
  float adam_beta1 = 0.9f;     // Adam first-moment decay (both networks)
  float adam_beta2 = 0.999f;   // Adam second-moment decay
  float adam_epsilon = 1e-8f;  // Adam epsilon
  float gamma = 0.99f;         // discount
  float tau = 0.001f;          // Polyak rate of both targets, after every gradient step

  // Networks.
  std::vector<int> actor_hidden{128, 128, 128};             // actor hidden widths (tanh output)
  std::vector<int> critic_hidden{128, 128, 128};            // critic hidden widths (linear output)
  nn::Activation hidden_activation = nn::Activation::kElu;  // of every hidden layer
  CriticActionJoin critic_action_join = CriticActionJoin::kAfterFirstHidden;  // authors' code

  // Schedule.
  int64_t pretrain_steps = 20000;     // gradient steps on all-expert batches before acting (L)
  double updates_per_env_step = 0.5;  // training-phase gradient steps per environment step
  double expert_fraction = 0.25;      // expert share of a training batch (fixed-ratio replay)
  bool prioritized_replay = false;    // the replay samples with PER (CoL+PER)
  PhaseLoss pretrain_loss = PhaseLoss::kActorCritic;  // what a pre-training step optimises
  PhaseLoss train_loss = PhaseLoss::kActorCritic;     // what a training step optimises

  // Where the paper and the authors' code differ (defaults follow the paper).
  bool bc_on_whole_batch = false;       // true: BC on every sample (authors' code), not only expert
  bool truncation_as_terminal = false;  // true: no bootstrap at time-limit ends (authors' code)
  bool use_importance_weights = true;   // weight the TD loss by batch.weight (PER)
  // From outside the paper (TD3's clipped double Q, Fujimoto et al. 2018): a second
  // critic, trained on the same targets; the TD target takes the smaller of the two
  // target critics' Q. The actor follows the first critic.
  bool twin_critic = false;
  // From outside the paper (Nair et al. 2018's Q-filter): in the RL phase, BC only on
  // the rows where the critic prefers the batch's action, Q(s, a) > Q(s, pi(s)).
  // Pre-training is unfiltered (the critic has seen nothing but the demonstrations),
  // and so are the first q_filter_after RL updates: from the start, the filter drops
  // nearly every BC row (the actor maximises the critic it is compared with) and the
  // policy runs off (docs/results.md, section 6).
  bool q_filter = false;
  int64_t q_filter_after = 0;  // RL-phase updates before the Q-filter applies

  // Input scaling (authors' early code: reward_scale 0.01, obs_clip 5).
  float reward_scale = 1.0f;  // rewards are multiplied by this before the TD target
  float obs_clip = 0.0f;      // > 0: observations clipped to [-obs_clip, obs_clip]

  uint64_t seed = 0;  // network initialisation
  int threads = 1;    // Eigen threads for the batched matrix products (needs OpenMP for > 1)
};

// The config of a named variant of Table 1 (and DDPG's own hyperparameters);
// an unknown name is an InvalidArgument error listing the known ones. "dapg"
// is known too: its CoL fields are unused (no CoL pre-training, no expert
// share), its settings are a DapgConfig (learner/dapg/config.h).
Result<CoLConfig> VariantConfig(std::string_view variant);

// Checks ranges and consistency; the error names the field.
Status ValidateConfig(const CoLConfig& config);

const char* PhaseLossName(PhaseLoss loss);
const char* CriticActionJoinName(CriticActionJoin join);

}  // namespace col::learner
