// GaussianPolicy: DAPG's stochastic policy, a ~ N(mu(s), diag(exp(log_std))^2)
// with an MLP mean (tanh hidden layers, linear output, as mjrl's GaussianMLP)
// and a state-independent log std, floored after every step. Gives the
// log-likelihood and its gradient, and flat parameter vectors (every layer's w
// then b, column-major, then log_std) for the natural gradient. A plain value:
// concurrent const use is safe, mutation needs one owner.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

#include "learner/nn/mlp.h"

namespace col::learner {

using FlatVector = Eigen::VectorXd;

class GaussianPolicy {
 public:
  // All weights zero, log std init_log_std; call Initialize.
  GaussianPolicy(int obs_dim, int action_dim, const std::vector<int>& hidden, float init_log_std,
                 float min_log_std);

  // The MLP library's fan-in uniform initialisation (output layer U(+-3e-3)).
  void Initialize(std::mt19937_64& rng);

  const nn::Mlp& mean() const { return mean_; }
  nn::Mlp& mutable_mean() { return mean_; }
  const nn::Vector& log_std() const { return log_std_; }
  // Sets the log std, floored at min_log_std. REQUIRES: action_dim values.
  void set_log_std(const nn::Vector& log_std);
  int obs_dim() const { return mean_.spec().input_dim; }
  int action_dim() const { return mean_.spec().output_dim; }

  int64_t NumParameters() const;
  FlatVector Flat() const;
  // Loads a flat vector (log std floored). REQUIRES: NumParameters() values.
  void SetFlat(const FlatVector& theta);
  // The mean network's parameters shaped from the mean part of a flat vector.
  nn::MlpParams MeanPart(const FlatVector& v) const;

  // The mean actions, action_dim x n, for observations obs_dim x n.
  nn::Matrix Mean(const nn::Matrix& obs) const;
  // log pi(a_i | s_i) per column.
  Eigen::VectorXd LogLikelihood(const nn::Matrix& obs, const nn::Matrix& actions) const;
  // sum_i weight_i * grad_theta log pi(a_i | s_i), flat.
  FlatVector LogLikelihoodGradient(const nn::Matrix& obs, const nn::Matrix& actions,
                                   const Eigen::VectorXd& weight) const;

 private:
  nn::Mlp mean_;
  nn::Vector log_std_;
  float min_log_std_;
};

// A flat vector of the mean network's parameters `params` followed by `tail`
// (the log-std part), in GaussianPolicy's order.
FlatVector Flatten(const nn::MlpParams& params, const Eigen::VectorXd& tail);

// mean_i KL(old(. | s_i) || next(. | s_i)) over the columns of obs.
// REQUIRES: both policies have the same shape.
double MeanKl(const GaussianPolicy& old, const GaussianPolicy& next, const nn::Matrix& obs);

}  // namespace col::learner
