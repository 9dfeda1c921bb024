#include "learner/dapg/npg.h"

#include <cmath>

namespace col::learner {

NpgStep NaturalGradientStep(const MatrixVectorProduct& fisher, const Eigen::VectorXd& g,
                            double delta, int cg_iterations, double cg_damping) {
  const MatrixVectorProduct damped = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    return fisher(v) + cg_damping * v;
  };
  const Eigen::VectorXd x = ConjugateGradient(damped, g, g, cg_iterations);
  NpgStep s;
  s.g_x = g.dot(x);
  // The authors' 1e-20 keeps a zero gradient from dividing by zero (the step is then 0).
  s.alpha = std::sqrt(std::fabs(delta / (s.g_x + 1e-20)));
  s.step = s.alpha * x;
  return s;
}

}  // namespace col::learner
