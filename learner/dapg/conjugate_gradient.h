// Conjugate gradient for A x = b with a symmetric positive definite A known only
// through products A v (the damped Fisher-vector product in NPG), as the
// authors' cg_solve: a fixed number of iterations from a starting guess,
// stopping early once r'r falls below a tolerance. A free function on values:
// thread-safe for distinct arguments.
#pragma once

#include <Eigen/Core>
#include <functional>

namespace col::learner {

using MatrixVectorProduct = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// Up to `iterations` CG iterations from x0. REQUIRES: iterations >= 1.
Eigen::VectorXd ConjugateGradient(const MatrixVectorProduct& a_times, const Eigen::VectorXd& b,
                                  Eigen::VectorXd x0, int iterations,
                                  double residual_tolerance = 1e-10);

}  // namespace col::learner
