#include "learner/nn/adam.h"

#include <gtest/gtest.h>

#include <cmath>

namespace col::learner::nn {
namespace {

TEST(AdamTest, MatchesHandComputedSteps) {
  MlpSpec spec{1, {}, 1};  // one weight, one bias
  Mlp net(spec);
  net.mutable_params().w[0](0, 0) = 1.0f;
  net.mutable_params().b[0](0) = -1.0f;
  const AdamConfig config{0.1f, 0.9f, 0.999f, 1e-8f};
  Adam adam(config, spec);
  MlpParams g = MlpParams::Zeros(spec);

  // Step 1: m_hat = g, v_hat = g^2, so each parameter moves by lr * sign(g).
  g.w[0](0, 0) = 0.5f;
  g.b[0](0) = -2.0f;
  adam.Step(g, &net);
  EXPECT_NEAR(net.params().w[0](0, 0), 1.0 - 0.1, 1e-6);
  EXPECT_NEAR(net.params().b[0](0), -1.0 + 0.1, 1e-6);
  EXPECT_EQ(adam.t(), 1u);

  // Step 2 by hand, in double.
  g.w[0](0, 0) = -1.5f;
  adam.Step(g, &net);
  const double m = 0.9 * (0.1 * 0.5) + 0.1 * -1.5;
  const double v = 0.999 * (0.001 * 0.25) + 0.001 * 2.25;
  const double m_hat = m / (1 - 0.81);
  const double v_hat = v / (1 - 0.999 * 0.999);
  const double expected = 0.9 - 0.1 * m_hat / (std::sqrt(v_hat) + 1e-8);
  EXPECT_NEAR(net.params().w[0](0, 0), expected, 1e-6);
  EXPECT_NEAR(adam.m().w[0](0, 0), m, 1e-7);
  EXPECT_NEAR(adam.v().w[0](0, 0), v, 1e-4 * v);  // float (1 - b2) is off by 1e-5
  // The bias kept a constant gradient: it moves by lr again.
  EXPECT_NEAR(net.params().b[0](0), -1.0 + 0.2, 1e-6);
}

}  // namespace
}  // namespace col::learner::nn
