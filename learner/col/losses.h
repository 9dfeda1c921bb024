// The CoL loss terms and their gradients, on networks of learner/nn. Pure
// functions of their arguments (the workspace is scratch owned by the caller):
// thread-safe for distinct workspaces. Formulas are in docs/learner.md.
#pragma once

#include "learner/nn/mlp.h"

namespace col::learner {

// One batch in network layout (one sample per column), after observation
// clipping and reward scaling.
struct TrainingBatch {
  nn::Matrix obs;          // obs_dim x n
  nn::Matrix action;       // action_dim x n
  nn::Matrix next_obs;     // obs_dim x n
  nn::RowVector reward;    // n, scaled
  nn::RowVector not_done;  // n, 0 where the TD target does not bootstrap
  nn::RowVector weight;    // n, importance weights (1 when unweighted)
  nn::RowVector bc_mask;   // n, 1 where the BC term applies (expert samples)
  int size() const { return static_cast<int>(obs.cols()); }
};

struct LossWeights {
  float q1 = 1.0f;
  float a = 1.0f;
  float bc = 1.0f;
  float l2q = 1e-5f;
  float l2pi = 1e-5f;
  // The Q-filter (Nair et al. 2018): BC only on the rows where the critic prefers
  // the batch's action to the policy's, Q(s, a) > Q(s, pi(s)).
  bool q_filter = false;
};

// Scratch reused across steps; reuse with the same batch size allocates nothing.
struct LossWorkspace {
  nn::MlpTape actor_target, critic_target, critic, actor;
  nn::MlpTape critic_data;  // Q(s, a) for the Q-filter
  nn::RowVector target;     // y_i
  nn::RowVector td;         // y_i - Q(s_i, a_i)
  nn::Matrix d_q;           // 1 x n
  nn::Matrix d_action;      // action_dim x n
  nn::Matrix bc_diff;       // action_dim x n
  nn::RowVector bc_mask;    // n, the batch's BC mask after the Q-filter
};

// y_i = r_i + gamma * not_done_i * Q'(s'_i, pi'(s'_i)) into ws->target.
void ComputeTdTargets(const nn::Mlp& actor_target, const nn::Mlp& critic_target,
                      const TrainingBatch& batch, float gamma, LossWorkspace* ws);

struct CriticLossValue {
  double total = 0;   // q1 * lambda_q1 + l2 * lambda_l2q
  double q1 = 0;      // mean_i w_i (y_i - Q(s_i, a_i))^2
  double l2 = 0;      // sum over critic weight matrices of W^2 / 2
  double q_mean = 0;  // mean_i Q(s_i, a_i)
};

// The critic's loss against ws->target (ComputeTdTargets first); fills ws->td.
// With `grad`, also its gradient with respect to the critic's parameters.
CriticLossValue CriticLoss(const nn::Mlp& critic, const TrainingBatch& batch,
                           const LossWeights& weights, LossWorkspace* ws, nn::MlpParams* grad);

struct ActorLossValue {
  double total = 0;    // lambda_a * a + lambda_bc * bc + lambda_l2pi * l2
  double a = 0;        // -mean_i Q(s_i, pi(s_i))
  double bc = 0;       // mean over BC samples and action dims of (pi(s) - a)^2 (0 if none)
  double l2 = 0;       // sum over actor weight matrices of W^2 / 2
  double bc_kept = 0;  // share of the BC rows the Q-filter kept (1 without it; 0 if none)
};

// The actor's loss through `critic` (not changed); lambda_a = 0 without the
// Q-filter skips the critic entirely. With `grad`, its gradient with respect to the actor.
ActorLossValue ActorLoss(const nn::Mlp& actor, const nn::Mlp& critic, const TrainingBatch& batch,
                         const LossWeights& weights, LossWorkspace* ws, nn::MlpParams* grad);

}  // namespace col::learner
