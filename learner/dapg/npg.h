// The natural policy gradient step of DAPG: x = (F + damping I)^-1 g by
// conjugate gradient (from x0 = g, as the authors' code), then the step
// alpha x with alpha = sqrt(delta / g'x). Under the quadratic model of the KL
// (KL ~ 1/2 s'F s) the step's mean KL is delta / 2, the authors' kl_dist.
// A free function on values: thread-safe for distinct arguments.
#pragma once

#include "learner/dapg/conjugate_gradient.h"

namespace col::learner {

struct NpgStep {
  Eigen::VectorXd step;  // alpha * x: add to the flat parameters
  double alpha = 0;      // sqrt(delta / |g'x|)
  double g_x = 0;        // g' (F + damping I)^-1 g, as CG found it
};

// `fisher` is the undamped F v. REQUIRES: cg_iterations >= 1, delta > 0.
NpgStep NaturalGradientStep(const MatrixVectorProduct& fisher, const Eigen::VectorXd& g,
                            double delta, int cg_iterations, double cg_damping);

}  // namespace col::learner
