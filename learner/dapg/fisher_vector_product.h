// FisherVectorProduct: F v for a GaussianPolicy on fixed observations, where F
// is the Hessian of mean_i KL(pi_theta(. | s_i) || pi_theta'(. | s_i)) in theta'
// at theta' = theta (the Fisher information of the policy), computed
// analytically without forming F: for the mean part J' diag(1/sigma^2) J v / n
// through a forward-mode pass (Mlp::ForwardTangent) and a backward pass; for
// the log std 2 v (the KL's curvature in log sigma). The forward pass is
// recorded once, so the conjugate gradient's products cost one tangent and one
// backward pass each. Not thread-safe: one owner (it reuses its tape).
#pragma once

#include "learner/dapg/gaussian_policy.h"

namespace col::learner {

class FisherVectorProduct {
 public:
  // `policy` outlives this object and does not change while it is used.
  FisherVectorProduct(const GaussianPolicy& policy, const nn::Matrix& obs);

  // F v. REQUIRES: v has policy.NumParameters() values.
  FlatVector operator()(const FlatVector& v);

 private:
  const GaussianPolicy& policy_;
  nn::MlpTape tape_;
  nn::Vector inv_var_;  // 1 / sigma^2 per action dim
  nn::MlpParams grads_;
};

}  // namespace col::learner
