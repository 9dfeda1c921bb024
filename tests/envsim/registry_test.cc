#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "envsim/degraded_expert.h"
#include "envsim/environment.h"
#include "envsim/environment_batch.h"
#include "envsim/expert.h"
#include "envsim/lunar_lander_expert.h"

namespace col::envsim {
namespace {

TEST(Registry, MakesLanderByNameAndGymAlias) {
  for (const char* name : {"lunar-lander-continuous", "LunarLanderContinuous-v2"}) {
    auto env = MakeEnvironment(name);
    ASSERT_TRUE(env.ok()) << env.status().ToString();
    EXPECT_EQ((*env)->spec().name, "lunar-lander-continuous");
  }
  auto sparse = MakeEnvironment("lunar-lander-continuous-sparse");
  ASSERT_TRUE(sparse.ok());
  EXPECT_EQ((*sparse)->spec().name, "lunar-lander-continuous-sparse");
}

TEST(Registry, MakesQuadrotorAndItsPilot) {
  auto env = MakeEnvironment("quadrotor-landing");
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  EXPECT_EQ((*env)->spec().name, "quadrotor-landing");
  auto expert = MakeExpert("quadrotor-landing", "heuristic", {.noise = 0.05f});
  ASSERT_TRUE(expert.ok()) << expert.status().ToString();
  std::vector<float> obs((*env)->spec().obs_dim), act((*env)->spec().action_dim);
  (*env)->Reset(1, obs);
  (*expert)->Reset(1);
  StepResult r;
  int steps = 0;
  do {
    (*expert)->Act(obs, act);
    r = (*env)->Step(act, obs);
    ++steps;
  } while (!r.terminated && !r.truncated);
  EXPECT_LE(steps, (*env)->spec().max_episode_steps);
  EXPECT_NE(r.end, END_UNSPECIFIED);
}

TEST(Registry, UnknownNameListsKnownOnes) {
  auto env = MakeEnvironment("cartpole");
  ASSERT_FALSE(env.ok());
  EXPECT_EQ(env.status().code(), StatusCode::kNotFound);
  EXPECT_NE(env.status().message().find("lunar-lander-continuous"), std::string::npos);
  EXPECT_NE(env.status().message().find("cartpole"), std::string::npos);
}

TEST(Registry, ListsCanonicalNames) {
  std::vector<std::string> names;
  for (const auto& s : ListEnvironments()) names.push_back(s.name);
  EXPECT_NE(std::find(names.begin(), names.end(), "lunar-lander-continuous"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "lunar-lander-continuous-sparse"), names.end());
  EXPECT_EQ(std::find(names.begin(), names.end(), "LunarLanderContinuous-v2"), names.end());
}

TEST(Registry, ExpertsAndBadQuality) {
  EXPECT_TRUE(MakeExpert("lunar-lander-continuous", "heuristic").ok());
  EXPECT_TRUE(MakeExpert("LunarLanderContinuous-v2", "heuristic", {.noise = 0.1f}).ok());
  auto missing = MakeExpert("lunar-lander-continuous", "human");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("heuristic"), std::string::npos);
  auto bad_noise = MakeExpert("lunar-lander-continuous", "heuristic", {.noise = -1.0f});
  ASSERT_FALSE(bad_noise.ok());
  EXPECT_NE(bad_noise.status().message().find("noise"), std::string::npos);
  auto bad_sluggish = MakeExpert("lunar-lander-continuous", "heuristic", {.sluggish = 1.5f});
  ASSERT_FALSE(bad_sluggish.ok());
  EXPECT_NE(bad_sluggish.status().message().find("sluggish"), std::string::npos);
}

// An expert that returns an ever-increasing action, to see repeats and noise.
class CountingExpert final : public Expert {
 public:
  void Reset(uint64_t) override { n_ = 0; }
  void Act(std::span<const float>, std::span<float> action) override {
    ++n_;
    for (float& a : action) a = 0.001f * n_;
  }

 private:
  int n_ = 0;
};

std::vector<float> Actions(DegradedExpert& e, uint64_t seed, int n) {
  e.Reset(seed);
  std::vector<float> out;
  const float obs[1] = {0};
  float a[2];
  for (int i = 0; i < n; ++i) {
    e.Act(obs, a);
    out.insert(out.end(), a, a + 2);
  }
  return out;
}

TEST(DegradedExpert, ReproducibleFromSeedAndClipped) {
  DegradedExpert e(std::make_unique<CountingExpert>(), {.noise = 2.0f, .sluggish = 0.3f}, {-1, -1},
                   {1, 1});
  const auto a = Actions(e, 7, 200), b = Actions(e, 7, 200), c = Actions(e, 8, 200);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  int at_bound = 0;
  for (float v : a) {
    EXPECT_GE(v, -1.0f);
    EXPECT_LE(v, 1.0f);
    at_bound += std::fabs(v) == 1.0f;
  }
  EXPECT_GT(at_bound, 50);  // std 2 noise clips often
}

TEST(DegradedExpert, SluggishRepeatsAboutThatShare) {
  DegradedExpert e(std::make_unique<CountingExpert>(), {.noise = 0.0f, .sluggish = 0.25f},
                   {-10, -10}, {10, 10});
  const auto a = Actions(e, 1, 4000);
  int repeats = 0;
  for (size_t t = 2; t < a.size(); t += 2) repeats += a[t] == a[t - 2];
  EXPECT_NEAR(repeats / 3999.0, 0.25, 0.03);
}

TEST(DegradedExpert, NoiseHasTheRequestedStd) {
  DegradedExpert e(std::make_unique<CountingExpert>(), {.noise = 0.1f}, {-10, -10}, {10, 10});
  const auto a = Actions(e, 3, 5000);
  double sum = 0, sq = 0;
  for (size_t t = 0; t < a.size(); ++t) {
    const double d = a[t] - 0.001 * (t / 2 + 1);
    sum += d;
    sq += d * d;
  }
  const double n = a.size(), mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sq / n - mean * mean), 0.1, 0.01);
}

TEST(DegradedExpert, NoisyHeuristicStillLandsMostly) {
  auto env = MakeEnvironment("lunar-lander-continuous");
  auto expert =
      MakeExpert("lunar-lander-continuous", "heuristic", {.noise = 0.1f, .sluggish = 0.1f});
  ASSERT_TRUE(env.ok() && expert.ok());
  int landed = 0;
  std::vector<float> obs(8);
  float act[2];
  for (uint64_t seed = 0; seed < 10; ++seed) {
    (*env)->Reset(seed, obs);
    (*expert)->Reset(seed);
    StepResult r;
    do {
      (*expert)->Act(obs, act);
      r = (*env)->Step(act, obs);
    } while (!r.terminated && !r.truncated);
    landed += r.end == END_LANDED;
  }
  EXPECT_GE(landed, 7);
}

TEST(EnvironmentBatch, MatchesSeparateEnvsAndAutoResets) {
  constexpr int kK = 3;
  auto batch =
      EnvironmentBatch::Make("lunar-lander-continuous", {.num_envs = kK, .first_seed = 10});
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  EnvironmentBatch& b = **batch;
  EXPECT_EQ(b.size(), kK);
  EXPECT_EQ(b.next_seed(), 10u + kK);
  // Reference: separate envs, each running seeds in the same order the batch hands them out.
  std::vector<float> actions(kK * 2);
  std::vector<double> batch_returns;
  std::vector<uint64_t> batch_seeds;
  int steps = 0;
  while (batch_returns.size() < 6) {
    for (int i = 0; i < kK; ++i) {
      LunarLanderHeuristic(b.obs(i), std::span<float>(actions).subspan(i * 2, 2));
    }
    b.Step(actions);
    ++steps;
    for (int i = 0; i < kK; ++i) {
      const BatchStepInfo& info = b.infos()[i];
      if (info.reset) {
        batch_returns.push_back(info.episode_return);
        batch_seeds.push_back(info.episode_seed);
        EXPECT_NE(b.episode_seed(i), info.episode_seed);
      }
    }
    ASSERT_LT(steps, 5000);
  }
  for (size_t e = 0; e < batch_returns.size(); ++e) {
    auto env = MakeEnvironment("lunar-lander-continuous");
    std::vector<float> obs(8);
    float act[2];
    (*env)->Reset(batch_seeds[e], obs);
    double ret = 0;
    StepResult r;
    do {
      LunarLanderHeuristic(obs, act);
      r = (*env)->Step(act, obs);
      ret += r.reward;
    } while (!r.terminated && !r.truncated);
    EXPECT_EQ(ret, batch_returns[e]) << "seed " << batch_seeds[e];
  }
}

TEST(EnvironmentBatch, RejectsBadSize) {
  auto batch = EnvironmentBatch::Make("lunar-lander-continuous", {.num_envs = 0});
  ASSERT_FALSE(batch.ok());
  EXPECT_NE(batch.status().message().find("num_envs"), std::string::npos);
  EXPECT_FALSE(EnvironmentBatch::Make("nope", {.num_envs = 2}).ok());
}

}  // namespace
}  // namespace col::envsim
