// The plausibility bounds of every registered environment's spec (which the
// replay checks every transition against) sit at least 10x above what the
// environment produces under uniform-random actions and under its scripted
// expert, so real data is never rejected while absurd values (reward 3e38,
// obs 1e9) are.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "envsim/environment.h"
#include "envsim/expert.h"

namespace col::envsim {
namespace {

struct Extremes {
  float obs = 0.0f;
  float reward = 0.0f;
};

// Runs `episodes` episodes with the expert (when given), the constant action
// `corner` (when not empty), or uniform-random actions.
Extremes Roll(Environment& env, Expert* expert, int episodes, uint64_t seed,
              const std::vector<float>& corner = {}) {
  const EnvironmentSpec& spec = env.spec();
  std::vector<float> obs(static_cast<size_t>(spec.obs_dim));
  std::vector<float> action(static_cast<size_t>(spec.action_dim));
  std::mt19937_64 rng(seed);
  Extremes x;
  for (int e = 0; e < episodes; ++e) {
    env.Reset(seed + static_cast<uint64_t>(e), obs);
    if (expert != nullptr) expert->Reset(seed + static_cast<uint64_t>(e));
    for (int t = 0; t < spec.max_episode_steps; ++t) {
      for (float v : obs) x.obs = std::max(x.obs, std::fabs(v));
      if (expert != nullptr) {
        expert->Act(obs, action);
      } else if (!corner.empty()) {
        action = corner;
      } else {
        for (int i = 0; i < spec.action_dim; ++i) {
          std::uniform_real_distribution<float> u(spec.action_low[static_cast<size_t>(i)],
                                                  spec.action_high[static_cast<size_t>(i)]);
          action[static_cast<size_t>(i)] = u(rng);
        }
      }
      const StepResult r = env.Step(action, obs);
      x.reward = std::max(x.reward, std::fabs(r.reward));
      if (r.terminated || r.truncated) break;
    }
    for (float v : obs) x.obs = std::max(x.obs, std::fabs(v));
  }
  return x;
}

TEST(PlausibilityTest, BoundsSitTenTimesAboveRandomAndExpertRollouts) {
  for (const EnvironmentSpec& spec : ListEnvironments()) {
    SCOPED_TRACE(spec.name);
    ASSERT_GT(spec.obs_abs_max, 0.0f) << "no observation bound";
    ASSERT_GT(spec.reward_abs_max, 0.0f) << "no reward bound";
    auto env = MakeEnvironment(spec.name);
    ASSERT_TRUE(env.ok()) << env.status().ToString();
    auto expert = MakeExpert(spec.name, "heuristic");
    ASSERT_TRUE(expert.ok()) << expert.status().ToString();
    const Extremes random = Roll(**env, nullptr, 40, 1);
    const Extremes scripted = Roll(**env, expert->get(), 20, 1000);
    std::printf(
        "%s: max |obs| random %.3g expert %.3g (bound %g); max |reward| random %.3g "
        "expert %.3g (bound %g)\n",
        spec.name.c_str(), random.obs, scripted.obs, spec.obs_abs_max, random.reward,
        scripted.reward, spec.reward_abs_max);
    for (const Extremes& x : {random, scripted}) {
      EXPECT_LE(10.0f * x.obs, spec.obs_abs_max);
      EXPECT_LE(10.0f * x.reward, spec.reward_abs_max);
    }
  }
}

// Held at a corner (or an edge's middle) of the action box for a whole episode (the lander's main
// engine at full throttle climbs for 1,000 steps: a real actor's early policy did
// this, and the first bound, 100, refused its chunks), each environment stays at
// least 2x inside its bounds: these are physical extremes, not typical values.
TEST(PlausibilityTest, ActionsHeldAtTheCornersOfTheBoxStayInsideTheBounds) {
  for (const EnvironmentSpec& spec : ListEnvironments()) {
    SCOPED_TRACE(spec.name);
    auto env = MakeEnvironment(spec.name);
    ASSERT_TRUE(env.ok()) << env.status().ToString();
    Extremes worst;
    // Every combination of low, middle and high per action dimension.
    int corners = 1;
    for (int i = 0; i < spec.action_dim; ++i) corners *= 3;
    for (int c = 0; c < corners; ++c) {
      std::vector<float> corner(static_cast<size_t>(spec.action_dim));
      for (int i = 0, code = c; i < spec.action_dim; ++i, code /= 3) {
        const auto k = static_cast<size_t>(i);
        const float lo = spec.action_low[k], hi = spec.action_high[k];
        corner[k] = code % 3 == 0 ? lo : code % 3 == 1 ? 0.5f * (lo + hi) : hi;
      }
      const Extremes x = Roll(**env, nullptr, 3, 7, corner);
      worst.obs = std::max(worst.obs, x.obs);
      worst.reward = std::max(worst.reward, x.reward);
    }
    std::printf(
        "%s: max |obs| at the action corners %.3g (bound %g), max |reward| %.3g (bound %g)\n",
        spec.name.c_str(), worst.obs, spec.obs_abs_max, worst.reward, spec.reward_abs_max);
    EXPECT_LE(2.0f * worst.obs, spec.obs_abs_max);
    EXPECT_LE(2.0f * worst.reward, spec.reward_abs_max);
  }
}

}  // namespace
}  // namespace col::envsim
