#include "learner/col/losses.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/learner/test_util.h"

namespace col::learner {
namespace {

using nn::Activation;
using nn::Matrix;
using nn::Mlp;
using nn::MlpParams;
using nn::MlpSpec;
using testing::GradientRelativeError;

constexpr double kTolerance = 1e-2;
constexpr int kObs = 3;
constexpr int kAct = 2;
constexpr int kN = 8;

Mlp RandomMlp(const MlpSpec& spec, uint64_t seed, float scale) {
  Mlp mlp(spec);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, scale);
  for (auto& w : mlp.mutable_params().w) {
    for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = normal(rng);
  }
  for (auto& b : mlp.mutable_params().b) {
    for (auto& x : b) x = normal(rng);
  }
  return mlp;
}

class LossesTest : public ::testing::Test {
 protected:
  LossesTest()
      : actor_(
            RandomMlp(MlpSpec{kObs, {6, 5}, kAct, Activation::kElu, Activation::kTanh}, 1, 0.5f)),
        critic_(RandomMlp(
            MlpSpec{kObs, {6, 5}, 1, Activation::kElu, Activation::kIdentity, kAct, 1}, 2, 0.5f)),
        actor_target_(RandomMlp(actor_.spec(), 3, 0.5f)),
        critic_target_(RandomMlp(critic_.spec(), 4, 0.5f)) {
    std::mt19937_64 rng(5);
    std::normal_distribution<float> normal;
    const auto fill = [&](Matrix* m, int rows) {
      m->resize(rows, kN);
      for (Eigen::Index i = 0; i < m->size(); ++i) m->data()[i] = normal(rng);
    };
    fill(&batch_.obs, kObs);
    fill(&batch_.next_obs, kObs);
    fill(&batch_.action, kAct);
    batch_.action = batch_.action.array().tanh();
    batch_.reward.resize(kN);
    batch_.not_done.resize(kN);
    batch_.weight.resize(kN);
    batch_.bc_mask.resize(kN);
    for (int i = 0; i < kN; ++i) {
      batch_.reward[i] = normal(rng);
      batch_.not_done[i] = i == 3 ? 0.0f : 1.0f;
      batch_.weight[i] = 0.25f + 0.25f * static_cast<float>(i);  // non-uniform (PER)
      batch_.bc_mask[i] = i < 3 ? 1.0f : 0.0f;
    }
    ComputeTdTargets(actor_target_, critic_target_, batch_, 0.9f, &ws_);
  }

  double CriticGradError(const LossWeights& w) {
    MlpParams grad = MlpParams::Zeros(critic_.spec());
    CriticLoss(critic_, batch_, w, &ws_, &grad);
    return GradientRelativeError(&critic_, grad, [&] {
      LossWorkspace ws = ws_;
      return CriticLoss(critic_, batch_, w, &ws, nullptr).total;
    });
  }

  double ActorGradError(const LossWeights& w) {
    MlpParams grad = MlpParams::Zeros(actor_.spec());
    ActorLoss(actor_, critic_, batch_, w, &ws_, &grad);
    return GradientRelativeError(&actor_, grad, [&] {
      LossWorkspace ws;
      return ActorLoss(actor_, critic_, batch_, w, &ws, nullptr).total;
    });
  }

  Mlp actor_, critic_, actor_target_, critic_target_;
  TrainingBatch batch_;
  LossWorkspace ws_;
};

TEST_F(LossesTest, TdTargetBootstrapsUnlessDone) {
  nn::MlpTape t1, t2;
  const Matrix next_a = actor_target_.Forward(batch_.next_obs, Matrix(), &t1);
  const Matrix q_next = critic_target_.Forward(batch_.next_obs, next_a, &t2);
  for (int i = 0; i < kN; ++i) {
    const float bootstrap = i == 3 ? 0.0f : 0.9f * q_next(0, i);
    EXPECT_FLOAT_EQ(ws_.target[i], batch_.reward[i] + bootstrap) << i;
  }
}

TEST_F(LossesTest, CriticLossValueIsTheWeightedMeanSquaredTdError) {
  const CriticLossValue v =
      CriticLoss(critic_, batch_, LossWeights{2.0f, 0, 0, 0.5f, 0}, &ws_, nullptr);
  nn::MlpTape t;
  const Matrix q = critic_.Forward(batch_.obs, batch_.action, &t);
  double q1 = 0;
  for (int i = 0; i < kN; ++i) {
    const double td = ws_.target[i] - q(0, i);
    EXPECT_NEAR(ws_.td[i], td, 1e-5);
    q1 += batch_.weight[i] * td * td;
  }
  q1 /= kN;
  EXPECT_NEAR(v.q1, q1, 1e-5);
  EXPECT_NEAR(v.total, 2.0 * q1 + 0.5 * nn::HalfSquaredWeightNorm(critic_.params()), 1e-4);
}

TEST_F(LossesTest, ImportanceWeightedQ1Gradient) {
  EXPECT_LT(CriticGradError(LossWeights{1.0f, 0, 0, 0, 0}), kTolerance);
}

TEST_F(LossesTest, UnweightedQ1Gradient) {
  batch_.weight.setOnes();
  EXPECT_LT(CriticGradError(LossWeights{1.0f, 0, 0, 0, 0}), kTolerance);
}

TEST_F(LossesTest, CriticL2Gradient) {
  EXPECT_LT(CriticGradError(LossWeights{0, 0, 0, 0.5f, 0}), kTolerance);
}

TEST_F(LossesTest, CriticCombinedGradient) {
  EXPECT_LT(CriticGradError(LossWeights{1.0f, 0, 0, 0.1f, 0}), kTolerance);
}

TEST_F(LossesTest, ActorQGradient) {
  EXPECT_LT(ActorGradError(LossWeights{0, 1.0f, 0, 0, 0}), kTolerance);
}

TEST_F(LossesTest, BcGradient) {
  EXPECT_LT(ActorGradError(LossWeights{0, 0, 1.0f, 0, 0}), kTolerance);
}

TEST_F(LossesTest, ActorL2Gradient) {
  EXPECT_LT(ActorGradError(LossWeights{0, 0, 0, 0, 0.5f}), kTolerance);
}

TEST_F(LossesTest, ActorCombinedGradient) {
  EXPECT_LT(ActorGradError(LossWeights{0, 1.0f, 2.0f, 0, 0.1f}), kTolerance);
}

TEST_F(LossesTest, BcAppliesToMaskedSamplesOnly) {
  const ActorLossValue v =
      ActorLoss(actor_, critic_, batch_, LossWeights{0, 0, 1.0f, 0, 0}, &ws_, nullptr);
  nn::MlpTape t;
  const Matrix pi = actor_.Forward(batch_.obs, Matrix(), &t);
  double bc = 0;
  for (int i = 0; i < 3; ++i) bc += (pi.col(i) - batch_.action.col(i)).squaredNorm();
  EXPECT_NEAR(v.bc, bc / (3 * kAct), 1e-6);
  EXPECT_DOUBLE_EQ(v.a, 0.0);  // lambda_a = 0 skips the critic

  const ActorLossValue with_q =
      ActorLoss(actor_, critic_, batch_, LossWeights{0, 1.0f, 0, 0, 0}, &ws_, nullptr);
  const Matrix q = critic_.Forward(batch_.obs, pi, &t);
  EXPECT_NEAR(with_q.a, -q.mean(), 1e-6);

  batch_.bc_mask.setZero();
  EXPECT_DOUBLE_EQ(ActorLoss(actor_, critic_, batch_, LossWeights{}, &ws_, nullptr).bc, 0.0);
}

// The Q-filter (Nair et al.): BC counts only the masked rows where the critic
// prefers the batch's action, Q(s, a) > Q(s, pi(s)); the mean stays over every
// masked row, and the Q term is unchanged.
TEST_F(LossesTest, QFilterKeepsTheRowsWhereTheCriticPrefersTheBatchAction) {
  batch_.bc_mask.setOnes();
  nn::MlpTape t, tq;
  const Matrix pi = actor_.Forward(batch_.obs, Matrix(), &t);
  const Matrix q_pi = critic_.Forward(batch_.obs, pi, &tq);
  nn::MlpTape td;
  const Matrix q_data = critic_.Forward(batch_.obs, batch_.action, &td);
  double bc = 0;
  int kept = 0;
  for (int i = 0; i < kN; ++i) {
    if (q_data(0, i) <= q_pi(0, i)) continue;
    bc += (pi.col(i) - batch_.action.col(i)).squaredNorm();
    ++kept;
  }
  // The random networks must split the rows, or the test shows nothing.
  ASSERT_GT(kept, 0);
  ASSERT_LT(kept, kN);

  LossWeights w{0, 1.0f, 1.0f, 0, 0};
  const ActorLossValue plain = ActorLoss(actor_, critic_, batch_, w, &ws_, nullptr);
  w.q_filter = true;
  const ActorLossValue filtered = ActorLoss(actor_, critic_, batch_, w, &ws_, nullptr);
  EXPECT_NEAR(filtered.bc, bc / (kN * kAct), 1e-6);
  EXPECT_LT(filtered.bc, plain.bc);
  EXPECT_DOUBLE_EQ(filtered.bc_kept, static_cast<double>(kept) / kN);
  EXPECT_DOUBLE_EQ(plain.bc_kept, 1.0);
  EXPECT_DOUBLE_EQ(filtered.a, plain.a);
  EXPECT_NEAR(filtered.a, -q_pi.mean(), 1e-6);

  // A row outside the BC mask stays out, whatever the critic says.
  batch_.bc_mask.setZero();
  EXPECT_DOUBLE_EQ(ActorLoss(actor_, critic_, batch_, w, &ws_, nullptr).bc, 0.0);
}

TEST_F(LossesTest, QFilteredActorGradient) {
  batch_.bc_mask.setOnes();
  LossWeights w{0, 1.0f, 2.0f, 0, 0.1f};
  w.q_filter = true;
  EXPECT_LT(ActorGradError(w), kTolerance);
}

}  // namespace
}  // namespace col::learner
