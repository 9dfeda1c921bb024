#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "actors/noise/gaussian.h"
#include "actors/noise/ornstein_uhlenbeck.h"

namespace col::actors {
namespace {

struct Moments {
  double mean = 0;
  double stddev = 0;
};

Moments Measure(const std::vector<float>& xs) {
  double sum = 0, sq = 0;
  for (float x : xs) sum += x;
  const double mean = sum / static_cast<double>(xs.size());
  for (float x : xs) sq += (x - mean) * (x - mean);
  return {mean, std::sqrt(sq / static_cast<double>(xs.size()))};
}

std::vector<float> Draw(ActionNoise& noise, int steps, int dim, int which) {
  std::vector<float> out;
  std::vector<float> sample(static_cast<size_t>(dim));
  for (int i = 0; i < steps; ++i) {
    noise.Sample(sample);
    out.push_back(sample[static_cast<size_t>(which)]);
  }
  return out;
}

TEST(GaussianNoiseTest, HasZeroMeanAndTheConfiguredSigma) {
  for (int dim = 0; dim < 2; ++dim) {
    GaussianNoise fresh(GaussianNoiseConfig{0.25f, 7});
    const Moments m = Measure(Draw(fresh, 50000, 2, dim));
    EXPECT_NEAR(m.mean, 0.0, 0.01);  // 4.5 standard errors
    EXPECT_NEAR(m.stddev, 0.25, 0.005);
  }
}

TEST(GaussianNoiseTest, IsDeterministicPerSeed) {
  GaussianNoise a(GaussianNoiseConfig{0.25f, 1}), b(GaussianNoiseConfig{0.25f, 1});
  GaussianNoise c(GaussianNoiseConfig{0.25f, 2});
  const auto xa = Draw(a, 100, 3, 1);
  EXPECT_EQ(xa, Draw(b, 100, 3, 1));
  EXPECT_NE(xa, Draw(c, 100, 3, 1));
}

TEST(OrnsteinUhlenbeckTest, StationaryStatisticsMatchTheProcess) {
  OrnsteinUhlenbeckConfig config;
  config.dt = 1.0f;  // the DDPG paper's per-step form: fast to mix
  config.seed = 3;
  OrnsteinUhlenbeckNoise noise(config, 2);
  Draw(noise, 1000, 2, 0);  // burn-in
  const Moments m = Measure(Draw(noise, 200000, 2, 0));
  const double expected = noise.StationaryStddev();  // 0.2 / sqrt(1 - 0.85^2) = 0.380
  EXPECT_NEAR(expected, 0.2 / std::sqrt(1 - 0.85 * 0.85), 1e-6);
  EXPECT_NEAR(m.mean, 0.0, 0.02);  // correlated samples: ~ 4 effective standard errors
  EXPECT_NEAR(m.stddev, expected, 0.01);
}

TEST(OrnsteinUhlenbeckTest, RevertsToTheMean) {
  OrnsteinUhlenbeckConfig config;
  config.sigma = 0.0f;  // deterministic: x_{k+1} = x_k + theta (mu - x_k) dt
  config.dt = 1.0f;
  config.mu = 0.5f;
  config.initial = 1.5f;
  OrnsteinUhlenbeckNoise noise(config, 1);
  std::vector<float> x(1);
  float expected = 1.5f;
  for (int i = 0; i < 20; ++i) {
    noise.Sample(x);
    expected += 0.15f * (0.5f - expected);
    EXPECT_FLOAT_EQ(x[0], expected) << i;
  }
  EXPECT_LT(std::abs(x[0] - 0.5f), 0.05f);
  noise.Reset();
  noise.Sample(x);
  EXPECT_FLOAT_EQ(x[0], 1.5f + 0.15f * (0.5f - 1.5f));
}

TEST(OrnsteinUhlenbeckTest, IsTemporallyCorrelated) {
  OrnsteinUhlenbeckConfig config;
  config.seed = 11;
  OrnsteinUhlenbeckNoise walk(config, 1);
  const auto xs = Draw(walk, 5000, 1, 0);
  double lag1 = 0, var = 0;
  for (size_t i = 1; i < xs.size(); ++i) lag1 += xs[i] * xs[i - 1];
  for (float v : xs) var += v * v;
  EXPECT_GT(lag1 / var, 0.95);  // Gaussian noise would give ~0
}

TEST(OrnsteinUhlenbeckTest, IsDeterministicPerSeedAndResetRestarts) {
  OrnsteinUhlenbeckConfig config;
  config.seed = 5;
  OrnsteinUhlenbeckNoise a(config, 2), b(config, 2);
  const auto xa = Draw(a, 200, 2, 1);
  EXPECT_EQ(xa, Draw(b, 200, 2, 1));
  config.seed = 6;
  OrnsteinUhlenbeckNoise c(config, 2);
  EXPECT_NE(xa, Draw(c, 200, 2, 1));
  // After Reset the state is mu again: the first step's magnitude is one
  // diffusion step, far below the accumulated excursion.
  a.Reset();
  std::vector<float> first(2);
  a.Sample(first);
  EXPECT_LT(std::abs(first[0]), 5 * 0.2 * std::sqrt(1e-2));
}

}  // namespace
}  // namespace col::actors
