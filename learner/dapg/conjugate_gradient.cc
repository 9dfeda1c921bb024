#include "learner/dapg/conjugate_gradient.h"

#include "idl/base/status.h"

namespace col::learner {

Eigen::VectorXd ConjugateGradient(const MatrixVectorProduct& a_times, const Eigen::VectorXd& b,
                                  Eigen::VectorXd x, int iterations, double residual_tolerance) {
  COL_CHECK(iterations >= 1 && x.size() == b.size());
  Eigen::VectorXd r = b - a_times(x);
  Eigen::VectorXd p = r;
  double rr = r.squaredNorm();
  for (int i = 0; i < iterations && rr >= residual_tolerance; ++i) {
    const Eigen::VectorXd ap = a_times(p);
    const double pap = p.dot(ap);
    if (!(pap > 0)) break;  // not positive definite along p (or p = 0): keep x
    const double step = rr / pap;
    x += step * p;
    r -= step * ap;
    const double rr_next = r.squaredNorm();
    p = r + (rr_next / rr) * p;
    rr = rr_next;
  }
  return x;
}

}  // namespace col::learner
