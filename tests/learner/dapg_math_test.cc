// DAPG's numerical pieces: conjugate gradient solves an SPD system; the
// analytic Fisher-vector product equals the Hessian of the mean KL built by
// finite differences on a tiny network; an NPG step's KL is what the step size
// promises; the log-likelihood gradient matches finite differences.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "learner/dapg/conjugate_gradient.h"
#include "learner/dapg/fisher_vector_product.h"
#include "learner/dapg/gaussian_policy.h"
#include "learner/dapg/npg.h"

namespace col::learner {
namespace {

constexpr int kObs = 3;
constexpr int kAct = 2;

GaussianPolicy TinyPolicy(uint64_t seed) {
  GaussianPolicy p(kObs, kAct, {4}, 0.0f, -3.0f);
  std::mt19937_64 rng(seed);
  p.Initialize(rng);
  // A mean that is not near zero everywhere and unequal stds, so every
  // block of the Fisher matters.
  FlatVector theta = p.Flat();
  std::normal_distribution<double> normal(0.0, 0.5);
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta[i] += normal(rng);
  theta.tail(kAct) << -0.4, 0.3;
  p.SetFlat(theta);
  return p;
}

nn::Matrix RandomObs(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  nn::Matrix m(kObs, n);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

TEST(DapgConjugateGradientTest, SolvesAnSpdSystem) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  const int n = 8;
  Eigen::MatrixXd m(n, n);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  const Eigen::MatrixXd a = m * m.transpose() + Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b[i] = normal(rng);
  const Eigen::VectorXd exact = a.ldlt().solve(b);
  int products = 0;
  const MatrixVectorProduct times = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    ++products;
    return a * v;
  };
  // n iterations solve an n-dimensional SPD system (up to rounding).
  const Eigen::VectorXd x = ConjugateGradient(times, b, b, n + 2, 1e-24);
  EXPECT_LT((x - exact).norm(), 1e-8 * exact.norm());
  EXPECT_LE(products, n + 3);
  // Fewer iterations still reduce the residual below the starting guess's.
  const Eigen::VectorXd x3 = ConjugateGradient(times, b, b, 3);
  EXPECT_LT((a * x3 - b).norm(), (a * b - b).norm());
}

// The Hessian in theta' of mean KL(pi_theta || pi_theta') at theta' = theta,
// by central second differences of MeanKl itself.
Eigen::MatrixXd FiniteDifferenceKlHessian(const GaussianPolicy& p, const nn::Matrix& obs) {
  const FlatVector theta = p.Flat();
  const Eigen::Index d = theta.size();
  const double h = 1e-2;
  GaussianPolicy q = p;
  const auto kl_at = [&](const FlatVector& t) {
    q.SetFlat(t);
    return MeanKl(p, q, obs);
  };
  Eigen::MatrixXd hess(d, d);
  for (Eigen::Index j = 0; j < d; ++j) {
    for (Eigen::Index k = j; k < d; ++k) {
      FlatVector pp = theta, pm = theta, mp = theta, mm = theta;
      pp[j] += h, pp[k] += h;
      pm[j] += h, pm[k] -= h;
      mp[j] -= h, mp[k] += h;
      mm[j] -= h, mm[k] -= h;
      hess(j, k) = hess(k, j) = (kl_at(pp) - kl_at(pm) - kl_at(mp) + kl_at(mm)) / (4 * h * h);
    }
  }
  return hess;
}

TEST(DapgFisherTest, FisherVectorProductEqualsTheExplicitKlHessian) {
  const GaussianPolicy p = TinyPolicy(3);
  const nn::Matrix obs = RandomObs(6, 4);
  const Eigen::MatrixXd explicit_fisher = FiniteDifferenceKlHessian(p, obs);
  FisherVectorProduct fvp(p, obs);
  const Eigen::Index d = p.NumParameters();
  ASSERT_EQ(d, 4 * 3 + 4 + 2 * 4 + 2 + 2);
  // Column by column: F e_j against the explicit matrix.
  const double scale = explicit_fisher.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.1);
  for (Eigen::Index j = 0; j < d; ++j) {
    const FlatVector col = fvp(FlatVector::Unit(d, j));
    for (Eigen::Index i = 0; i < d; ++i) {
      EXPECT_NEAR(col[i], explicit_fisher(i, j), 2e-3 * scale) << "F(" << i << ", " << j << ")";
    }
  }
  // And along a random direction.
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal;
  FlatVector v(d);
  for (Eigen::Index i = 0; i < d; ++i) v[i] = normal(rng);
  EXPECT_LT((fvp(v) - explicit_fisher * v).norm(), 2e-3 * (explicit_fisher * v).norm());
}

TEST(DapgGaussianPolicyTest, LogLikelihoodGradientMatchesFiniteDifferences) {
  GaussianPolicy p = TinyPolicy(5);
  const nn::Matrix obs = RandomObs(4, 6);
  nn::Matrix actions = p.Mean(obs);
  actions.array() += 0.7f;
  Eigen::VectorXd weight(4);
  weight << 1.0, -0.5, 2.0, 0.25;
  const FlatVector g = p.LogLikelihoodGradient(obs, actions, weight);
  const FlatVector theta = p.Flat();
  const double h = 1e-3;
  for (Eigen::Index j = 0; j < theta.size(); ++j) {
    FlatVector plus = theta, minus = theta;
    plus[j] += h;
    minus[j] -= h;
    p.SetFlat(plus);
    const double up = weight.dot(p.LogLikelihood(obs, actions));
    p.SetFlat(minus);
    const double down = weight.dot(p.LogLikelihood(obs, actions));
    EXPECT_NEAR(g[j], (up - down) / (2 * h), 2e-3 * (1 + std::abs(g[j]))) << "parameter " << j;
  }
}

TEST(DapgNpgTest, TheKlOfAStepIsHalfOfDelta) {
  // alpha = sqrt(delta / g'F^-1 g) puts the step s = alpha F^-1 g where the
  // quadratic model of the KL, s'F s / 2, equals delta / 2 (the authors'
  // kl_dist = normalized_step_size / 2).
  const GaussianPolicy p = TinyPolicy(7);
  const nn::Matrix obs = RandomObs(64, 8);
  std::mt19937_64 rng(10);
  std::normal_distribution<float> normal;
  nn::Matrix actions = p.Mean(obs);
  for (Eigen::Index i = 0; i < actions.size(); ++i) actions.data()[i] += normal(rng);
  Eigen::VectorXd adv(64);
  for (int i = 0; i < 64; ++i) adv[i] = normal(rng);
  const FlatVector g = p.LogLikelihoodGradient(obs, actions, adv) / 64.0;
  FisherVectorProduct fvp(p, obs);
  const auto step_kl = [&](double delta, int cg_iterations, double damping) {
    const NpgStep step = NaturalGradientStep([&](const FlatVector& v) { return fvp(v); }, g, delta,
                                             cg_iterations, damping);
    EXPECT_GT(step.alpha, 0);
    EXPECT_GT(g.dot(step.step), 0);  // the step ascends the linearised objective
    GaussianPolicy next = p;
    next.SetFlat(p.Flat() + step.step);
    return MeanKl(p, next, obs);
  };
  // The authors' 10 CG iterations and damping 1e-4. Measured on this net: 10 %
  // below the model at delta 1e-3 (CG's partial solve), 22 % at 0.05 (the
  // KL's higher-order terms; the net is far from linear).
  for (double delta : {1e-3, 0.01, 0.05}) {
    EXPECT_NEAR(step_kl(delta, 10, 1e-4), delta / 2, 0.25 * delta / 2) << "delta " << delta;
  }
}

TEST(DapgGaussianPolicyTest, LogStdIsFlooredAndKlOfIdenticalPoliciesIsZero) {
  GaussianPolicy p = TinyPolicy(11);
  FlatVector theta = p.Flat();
  theta.tail(kAct) << -5.0, 1.0;
  p.SetFlat(theta);
  EXPECT_FLOAT_EQ(p.log_std()[0], -3.0f);
  EXPECT_FLOAT_EQ(p.log_std()[1], 1.0f);
  const nn::Matrix obs = RandomObs(5, 12);
  EXPECT_DOUBLE_EQ(MeanKl(p, p, obs), 0.0);
}

}  // namespace
}  // namespace col::learner
