// Helpers shared by the learner tests: synthetic batches and a central
// finite-difference gradient check. Not thread-safe (plain functions on values).
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "idl/core/batch.h"
#include "learner/nn/mlp.h"
#include "learner/tools/bench_update.h"

namespace col::learner::testing {

// A batch of n rows, the first n_expert from the expert buffer, no terminals.
inline Batch MakeBatch(int n, int obs_dim, int action_dim, int n_expert, uint64_t seed) {
  return SyntheticBatch(n, obs_dim, action_dim, n_expert, /*terminal_fraction=*/0.0f, seed);
}

// Relative error ||fd - analytic|| / max(||fd||, ||analytic||) over every
// parameter of `net`, where fd is the central difference of `loss` (which
// reads net's current parameters) with step eps.
inline double GradientRelativeError(nn::Mlp* net, const nn::MlpParams& analytic,
                                    const std::function<double()>& loss, float eps = 1e-3f) {
  double diff2 = 0, fd2 = 0, an2 = 0;
  const auto visit = [&](float* p, const float* g, Eigen::Index size) {
    for (Eigen::Index i = 0; i < size; ++i) {
      const float keep = p[i];
      p[i] = keep + eps;
      const double up = loss();
      p[i] = keep - eps;
      const double down = loss();
      p[i] = keep;
      const double fd = (up - down) / (2.0 * static_cast<double>(eps));
      diff2 += (fd - g[i]) * (fd - g[i]);
      fd2 += fd * fd;
      an2 += static_cast<double>(g[i]) * g[i];
    }
  };
  nn::MlpParams& p = net->mutable_params();
  for (size_t k = 0; k < p.w.size(); ++k) {
    visit(p.w[k].data(), analytic.w[k].data(), p.w[k].size());
    visit(p.b[k].data(), analytic.b[k].data(), p.b[k].size());
  }
  const double scale = std::max(std::sqrt(fd2), std::sqrt(an2));
  return scale == 0 ? 0 : std::sqrt(diff2) / scale;
}

// Same check for the gradient with respect to an input matrix.
inline double InputRelativeError(nn::Matrix* x, const nn::Matrix& analytic,
                                 const std::function<double()>& loss, float eps = 1e-3f) {
  double diff2 = 0, fd2 = 0, an2 = 0;
  for (Eigen::Index i = 0; i < x->size(); ++i) {
    const float keep = x->data()[i];
    x->data()[i] = keep + eps;
    const double up = loss();
    x->data()[i] = keep - eps;
    const double down = loss();
    x->data()[i] = keep;
    const double fd = (up - down) / (2.0 * static_cast<double>(eps));
    const double g = analytic.data()[i];
    diff2 += (fd - g) * (fd - g);
    fd2 += fd * fd;
    an2 += g * g;
  }
  const double scale = std::max(std::sqrt(fd2), std::sqrt(an2));
  return scale == 0 ? 0 : std::sqrt(diff2) / scale;
}

}  // namespace col::learner::testing
