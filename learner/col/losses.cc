#include "learner/col/losses.h"

namespace col::learner {
namespace {

// grad->w += lambda * W for every weight matrix (the gradient of lambda * W^2 / 2).
void AddL2Gradient(const nn::MlpParams& params, float lambda, nn::MlpParams* grad) {
  if (lambda == 0.0f) return;
  for (size_t k = 0; k < params.w.size(); ++k) grad->w[k] += lambda * params.w[k];
}

}  // namespace

void ComputeTdTargets(const nn::Mlp& actor_target, const nn::Mlp& critic_target,
                      const TrainingBatch& batch, float gamma, LossWorkspace* ws) {
  const nn::Matrix& next_action =
      actor_target.Forward(batch.next_obs, nn::Matrix(), &ws->actor_target);
  const nn::Matrix& q_next = critic_target.Forward(batch.next_obs, next_action, &ws->critic_target);
  ws->target = batch.reward.array() + gamma * batch.not_done.array() * q_next.row(0).array();
}

CriticLossValue CriticLoss(const nn::Mlp& critic, const TrainingBatch& batch,
                           const LossWeights& weights, LossWorkspace* ws, nn::MlpParams* grad) {
  const int n = batch.size();
  const nn::Matrix& q = critic.Forward(batch.obs, batch.action, &ws->critic);
  ws->td = ws->target - q.row(0);
  CriticLossValue v;
  v.q1 = static_cast<double>((batch.weight.array() * ws->td.array().square()).sum()) / n;
  v.l2 = nn::HalfSquaredWeightNorm(critic.params());
  v.q_mean = static_cast<double>(q.sum()) / n;
  v.total = weights.q1 * v.q1 + weights.l2q * v.l2;
  if (grad != nullptr) {
    ws->d_q.resize(1, n);
    ws->d_q.row(0) = (-2.0f * weights.q1 / static_cast<float>(n)) *
                     (batch.weight.array() * ws->td.array()).matrix();
    critic.Backward(&ws->critic, ws->d_q, grad, nullptr, nullptr);
    AddL2Gradient(critic.params(), weights.l2q, grad);
  }
  return v;
}

ActorLossValue ActorLoss(const nn::Mlp& actor, const nn::Mlp& critic, const TrainingBatch& batch,
                         const LossWeights& weights, LossWorkspace* ws, nn::MlpParams* grad) {
  const int n = batch.size();
  const auto action_dim = static_cast<int>(batch.action.rows());
  const nn::Matrix& pi = actor.Forward(batch.obs, nn::Matrix(), &ws->actor);
  ActorLossValue v;
  ws->d_action.resize(action_dim, n);
  const nn::RowVector* bc_mask = &batch.bc_mask;
  if (weights.a != 0.0f || weights.q_filter) {
    const nn::Matrix& q = critic.Forward(batch.obs, pi, &ws->critic);
    v.a = -static_cast<double>(q.sum()) / n;
    if (weights.q_filter) {
      const nn::Matrix& q_data = critic.Forward(batch.obs, batch.action, &ws->critic_data);
      ws->bc_mask =
          batch.bc_mask.array() * (q_data.row(0).array() > q.row(0).array()).cast<float>();
      bc_mask = &ws->bc_mask;
    }
  }
  if (grad != nullptr && weights.a != 0.0f) {
    ws->d_q.setConstant(1, n, -weights.a / static_cast<float>(n));
    critic.Backward(&ws->critic, ws->d_q, nullptr, &ws->d_action, nullptr);
  } else if (grad != nullptr) {
    ws->d_action.setZero();
  }
  // The mean over the BC rows: the rows the Q-filter drops count as 0, so the
  // term's scale does not grow as the filter keeps fewer.
  const float bc_rows = batch.bc_mask.sum();
  if (bc_rows > 0.0f) {
    v.bc_kept = weights.q_filter ? static_cast<double>(bc_mask->sum() / bc_rows) : 1.0;
    const float norm = 1.0f / (bc_rows * static_cast<float>(action_dim));
    ws->bc_diff.noalias() = (pi - batch.action) * bc_mask->asDiagonal();
    v.bc = static_cast<double>(ws->bc_diff.squaredNorm()) * norm;
    if (grad != nullptr && weights.bc != 0.0f)
      ws->d_action += (2.0f * weights.bc * norm) * ws->bc_diff;
  }
  v.l2 = nn::HalfSquaredWeightNorm(actor.params());
  v.total = weights.a * v.a + weights.bc * v.bc + weights.l2pi * v.l2;
  if (grad != nullptr) {
    actor.Backward(&ws->actor, ws->d_action, grad, nullptr, nullptr);
    AddL2Gradient(actor.params(), weights.l2pi, grad);
  }
  return v;
}

}  // namespace col::learner
