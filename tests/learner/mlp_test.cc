#include "learner/nn/mlp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "learner/nn/adam.h"
#include "tests/learner/test_util.h"

namespace col::learner::nn {
namespace {

using testing::GradientRelativeError;
using testing::InputRelativeError;

constexpr double kTolerance = 1e-2;  // a wrong sign or factor gives >= 0.3

Matrix RandomMatrix(int rows, int cols, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal;
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

// Weights large enough that every activation is exercised away from zero.
Mlp RandomMlp(const MlpSpec& spec, uint64_t seed) {
  Mlp mlp(spec);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 0.6f);
  for (auto& w : mlp.mutable_params().w) {
    for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = normal(rng);
  }
  for (auto& b : mlp.mutable_params().b) {
    for (auto& x : b) x = normal(rng);
  }
  return mlp;
}

struct GradCase {
  Activation hidden;
  Activation output;
  int side_dim;
  int side_layer;
};

class MlpGradientTest : public ::testing::TestWithParam<GradCase> {};

TEST_P(MlpGradientTest, MatchesFiniteDifferences) {
  const GradCase c = GetParam();
  MlpSpec spec{3, {5, 4}, 2, c.hidden, c.output, c.side_dim, c.side_layer};
  Mlp mlp = RandomMlp(spec, 7);
  const int n = 6;
  Matrix x = RandomMatrix(3, n, 1);
  Matrix side = c.side_dim > 0 ? RandomMatrix(c.side_dim, n, 2) : Matrix();
  const Matrix coeff = RandomMatrix(2, n, 3);  // loss = sum(coeff .* y)
  MlpTape tape;
  const auto loss = [&] {
    MlpTape t;
    return static_cast<double>(coeff.cwiseProduct(mlp.Forward(x, side, &t)).sum());
  };
  mlp.Forward(x, side, &tape);
  MlpParams grads = MlpParams::Zeros(spec);
  Matrix d_input(3, n), d_side(c.side_dim, n);
  mlp.Backward(&tape, coeff, &grads, c.side_dim > 0 ? &d_side : nullptr, &d_input);

  EXPECT_LT(GradientRelativeError(&mlp, grads, loss), kTolerance);
  EXPECT_LT(InputRelativeError(&x, d_input, loss), kTolerance);
  if (c.side_dim > 0) {
    EXPECT_LT(InputRelativeError(&side, d_side, loss), kTolerance);
  }

  // Without parameter gradients, the side-input gradient is the same.
  if (c.side_dim > 0) {
    Matrix d_side_only(c.side_dim, n);
    mlp.Forward(x, side, &tape);
    mlp.Backward(&tape, coeff, nullptr, &d_side_only, nullptr);
    EXPECT_TRUE(d_side_only.isApprox(d_side, 1e-5f));
  }
}

INSTANTIATE_TEST_SUITE_P(Activations, MlpGradientTest,
                         ::testing::Values(GradCase{Activation::kElu, Activation::kIdentity, 0, 0},
                                           GradCase{Activation::kRelu, Activation::kIdentity, 0, 0},
                                           GradCase{Activation::kTanh, Activation::kTanh, 0, 0},
                                           GradCase{Activation::kIdentity, Activation::kElu, 0, 0},
                                           GradCase{Activation::kElu, Activation::kRelu, 0, 0},
                                           GradCase{Activation::kElu, Activation::kTanh, 2, 0},
                                           GradCase{Activation::kElu, Activation::kIdentity, 2, 1},
                                           GradCase{Activation::kRelu, Activation::kIdentity, 3,
                                                    2}));

TEST(ActivationTest, ValuesAtKnownPoints) {
  MlpSpec spec{1, {}, 1, Activation::kIdentity, Activation::kElu};
  for (auto [act, z, want] : {std::tuple{Activation::kElu, -1.0f, std::exp(-1.0f) - 1.0f},
                              {Activation::kElu, 2.0f, 2.0f},
                              {Activation::kRelu, -3.0f, 0.0f},
                              {Activation::kRelu, 3.0f, 3.0f},
                              {Activation::kTanh, 0.5f, std::tanh(0.5f)},
                              {Activation::kIdentity, -4.0f, -4.0f}}) {
    spec.output_activation = act;
    Mlp mlp(spec);
    mlp.mutable_params().w[0](0, 0) = 1.0f;
    float y = 0;
    float scratch[2];
    mlp.ForwardOne(&z, nullptr, &y, scratch);
    EXPECT_NEAR(y, want, 1e-6) << ActivationName(act) << " at " << z;
  }
}

TEST(MlpTest, SingleSampleForwardMatchesBatched) {
  MlpSpec spec{8, {128, 128, 128}, 2, Activation::kElu, Activation::kTanh};
  Mlp mlp = RandomMlp(spec, 3);
  const Matrix x = RandomMatrix(8, 5, 4);
  MlpTape tape;
  const Matrix y = mlp.Forward(x, Matrix(), &tape);
  std::vector<float> scratch(static_cast<size_t>(mlp.ScratchSize()));
  for (int i = 0; i < 5; ++i) {
    float out[2];
    mlp.ForwardOne(x.col(i).data(), nullptr, out, scratch.data());
    EXPECT_NEAR(out[0], y(0, i), 1e-5);
    EXPECT_NEAR(out[1], y(1, i), 1e-5);
  }
}

TEST(MlpTest, SideInputSingleSampleMatchesBatched) {
  MlpSpec spec{4, {6, 5}, 1, Activation::kElu, Activation::kIdentity, 2, 1};
  Mlp mlp = RandomMlp(spec, 5);
  const Matrix x = RandomMatrix(4, 3, 6);
  const Matrix a = RandomMatrix(2, 3, 7);
  MlpTape tape;
  const Matrix q = mlp.Forward(x, a, &tape);
  std::vector<float> scratch(static_cast<size_t>(mlp.ScratchSize()));
  for (int i = 0; i < 3; ++i) {
    float out = 0;
    mlp.ForwardOne(x.col(i).data(), a.col(i).data(), &out, scratch.data());
    EXPECT_NEAR(out, q(0, i), 1e-5);
  }
}

// col's initialisation is DDPG's (Lillicrap et al.): fan-in uniform weights and
// biases in the hidden layers, not the authors' Glorot-uniform kernels with zero
// biases (docs/learner.md says which): the hidden bounds exceed Glorot's
// (sqrt(6 / (8 + 128)) = 0.21 for the first layer) and the biases are not zero.
TEST(MlpTest, InitialisationIsDdpgFanInUniform) {
  MlpSpec spec{8, {128, 64}, 2, Activation::kElu, Activation::kTanh, 2, 1};
  Mlp mlp(spec);
  std::mt19937_64 rng(1);
  mlp.Initialize(rng);
  const MlpParams& p = mlp.params();
  const float b0 = 1.0f / std::sqrt(8.0f);
  const float b1 = 1.0f / std::sqrt(128.0f + 2.0f);  // side input counts in fan-in
  EXPECT_LE(p.w[0].cwiseAbs().maxCoeff(), b0);
  EXPECT_GT(p.w[0].cwiseAbs().maxCoeff(), 0.9f * b0);
  EXPECT_LE(p.w[1].cwiseAbs().maxCoeff(), b1);
  EXPECT_GT(p.w[1].cwiseAbs().maxCoeff(), 0.9f * b1);
  EXPECT_LE(p.b[0].cwiseAbs().maxCoeff(), b0);
  EXPECT_GT(p.b[0].cwiseAbs().maxCoeff(), 0.5f * b0);
  EXPECT_LE(p.b[1].cwiseAbs().maxCoeff(), b1);
  EXPECT_GT(p.b[1].cwiseAbs().maxCoeff(), 0.5f * b1);
  EXPECT_LE(p.w[2].cwiseAbs().maxCoeff(), 3e-3f);
  EXPECT_LE(p.b[2].cwiseAbs().maxCoeff(), 3e-3f);
  EXPECT_GT(p.w[2].cwiseAbs().maxCoeff(), 1e-3f);
  // Seeded: the same seed gives the same weights, another seed different ones.
  Mlp again(spec), other(spec);
  std::mt19937_64 rng_again(1), rng_other(2);
  again.Initialize(rng_again);
  other.Initialize(rng_other);
  EXPECT_EQ(again.params().w[1], p.w[1]);
  EXPECT_NE(other.params().w[1], p.w[1]);
}

TEST(MlpTest, PolyakAveragesTowardsTheSource) {
  MlpSpec spec{2, {3}, 1};
  Mlp source(spec), target(spec);
  for (auto& w : source.mutable_params().w) w.setConstant(1.0f);
  for (auto& b : source.mutable_params().b) b.setConstant(-2.0f);
  PolyakUpdate(source, 0.1f, &target);
  EXPECT_FLOAT_EQ(target.params().w[0](1, 1), 0.1f);
  EXPECT_FLOAT_EQ(target.params().b[1](0), -0.2f);
  PolyakUpdate(source, 0.1f, &target);
  EXPECT_FLOAT_EQ(target.params().w[1](0, 2), 0.19f);
  EXPECT_FLOAT_EQ(target.params().b[0](2), -0.38f);
}

TEST(MlpTest, HalfSquaredWeightNormSkipsBiases) {
  MlpSpec spec{2, {3}, 1};
  Mlp mlp(spec);
  mlp.mutable_params().w[0].setConstant(2.0f);  // 6 entries: 24
  mlp.mutable_params().w[1].setConstant(1.0f);  // 3 entries: 3
  mlp.mutable_params().b[0].setConstant(100.0f);
  EXPECT_DOUBLE_EQ(HalfSquaredWeightNorm(mlp.params()), 13.5);
}

TEST(MlpTest, FitsASmoothRegressionProblem) {
  MlpSpec spec{1, {32, 32}, 1, Activation::kElu, Activation::kIdentity};
  Mlp mlp(spec);
  std::mt19937_64 rng(3);
  mlp.Initialize(rng);
  const int n = 128;
  Matrix x(1, n), y(1, n);
  for (int i = 0; i < n; ++i) {
    x(0, i) = -2.0f + 4.0f * static_cast<float>(i) / (n - 1);
    y(0, i) = std::sin(2.0f * x(0, i));
  }
  Adam adam(AdamConfig{3e-3f}, spec);
  MlpTape tape;
  MlpParams grads = MlpParams::Zeros(spec);
  const auto mse = [&] {
    const Matrix& out = mlp.Forward(x, Matrix(), &tape);
    return static_cast<double>((out - y).squaredNorm()) / n;
  };
  const double initial = mse();
  for (int step = 0; step < 3000; ++step) {
    const Matrix& out = mlp.Forward(x, Matrix(), &tape);
    const Matrix d = (2.0f / n) * (out - y);
    mlp.Backward(&tape, d, &grads, nullptr, nullptr);
    adam.Step(grads, &mlp);
  }
  EXPECT_LT(mse(), initial / 100.0) << "initial " << initial;
}

TEST(MlpSpecTest, ArchitectureString) {
  MlpSpec actor{8, {128, 128, 128}, 2, Activation::kElu, Activation::kTanh};
  EXPECT_EQ(actor.Architecture(), "mlp 8-128-128-128-2 elu tanh");
  MlpSpec critic{8, {128, 128, 128}, 1, Activation::kElu, Activation::kIdentity, 2, 1};
  EXPECT_EQ(critic.Architecture(), "mlp 8-128-128-128-1 elu identity side 2@1");
  EXPECT_EQ(critic.InputWidth(1), 130);
  EXPECT_EQ(critic.InputWidth(0), 8);
}

}  // namespace
}  // namespace col::learner::nn
