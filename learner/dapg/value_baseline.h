// ValueBaseline: DAPG's value function for GAE, as the authors' MLPBaseline: an
// MLP (ReLU hidden layers, linear output) on features clip(obs, +-10) / 10 and
// (t / 1000)^1..4 (t = step within the episode), fitted to discounted returns
// by Adam on shuffled minibatches. Not thread-safe: one owner.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

#include "learner/dapg/gae.h"
#include "learner/nn/adam.h"
#include "learner/nn/mlp.h"

namespace col::learner {

struct ValueBaselineConfig {
  std::vector<int> hidden{128, 128};  // hidden widths
  float learning_rate = 1e-3f;        // Adam learning rate
  int epochs = 2;                     // passes per Fit
  int batch_size = 64;                // samples per Adam step
};

class ValueBaseline {
 public:
  ValueBaseline(int obs_dim, const ValueBaselineConfig& config);

  void Initialize(std::mt19937_64& rng);

  // Features of every row, (obs_dim + 4) x n, the time index restarting at
  // each episode's first row.
  static nn::Matrix Features(const nn::Matrix& obs, const std::vector<Episode>& episodes);

  // V per column of `features`.
  Eigen::VectorXd Predict(const nn::Matrix& features) const;

  // epochs x floor(n / batch_size) Adam steps on the MSE to `returns`, each
  // epoch on a fresh permutation drawn from `rng`. Returns the mean squared
  // error before fitting.
  double Fit(const nn::Matrix& features, const Eigen::VectorXd& returns, std::mt19937_64& rng);

  const nn::Mlp& net() const { return net_; }
  nn::Mlp& mutable_net() { return net_; }
  const nn::Adam& adam() const { return adam_; }
  nn::Adam& mutable_adam() { return adam_; }

 private:
  ValueBaselineConfig config_;
  nn::Mlp net_;
  nn::Adam adam_;
};

}  // namespace col::learner
