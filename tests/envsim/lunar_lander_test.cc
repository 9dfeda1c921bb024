#include "envsim/lunar_lander.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "envsim/gym_rng.h"
#include "envsim/lunar_lander_expert.h"
#include "tests/envsim/reference_data.h"

namespace col::envsim {
namespace {

struct Episode {
  double ret = 0.0;  // sum of the per-step float rewards, in double
  int length = 0;
  EndReason end = END_UNSPECIFIED;
  std::vector<float> rewards;
};

enum class Policy { kHeuristic, kRandom };

// Runs one episode as the reference scripts did: env.seed(s); reset(); and for
// random actions numpy.random.RandomState(s).uniform(-1, 1, 2) per step.
Episode RunEpisode(LunarLander& env, uint64_t seed, Policy policy) {
  std::vector<float> obs(8);
  float action[2];
  NumpyRandomState act_rng = NumpyRandomState::FromLegacySeed(static_cast<uint32_t>(seed));
  env.Reset(seed, obs);
  Episode e;
  for (;;) {
    if (policy == Policy::kHeuristic) {
      LunarLanderHeuristic(obs, action);
    } else {
      action[0] = static_cast<float>(act_rng.Uniform(-1.0, 1.0));
      action[1] = static_cast<float>(act_rng.Uniform(-1.0, 1.0));
    }
    const StepResult r = env.Step(action, obs);
    e.ret += r.reward;
    e.rewards.push_back(r.reward);
    ++e.length;
    if (r.terminated || r.truncated) {
      e.end = r.end;
      EXPECT_NE(r.end, END_UNSPECIFIED);
      EXPECT_EQ(r.truncated, r.end == END_TIME_LIMIT);
      return e;
    }
    EXPECT_EQ(r.end, END_UNSPECIFIED);
  }
}

TEST(LunarLander, SpecMatchesGym) {
  LunarLander env;
  EXPECT_EQ(env.spec().name, "lunar-lander-continuous");
  EXPECT_EQ(env.spec().obs_dim, 8);
  EXPECT_EQ(env.spec().action_dim, 2);
  EXPECT_EQ(env.spec().max_episode_steps, 1000);
  EXPECT_EQ(env.spec().action_low, (std::vector<float>{-1.0f, -1.0f}));
  EXPECT_EQ(env.spec().action_high, (std::vector<float>{1.0f, 1.0f}));
}

TEST(LunarLander, ResetInfoMatchesReferenceExactly) {
  const auto csv = testing::ReadReferenceCsv("reset_info.csv");
  ASSERT_EQ(csv.rows.size(), 100u);
  LunarLander env;
  std::vector<float> obs(8);
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    const uint64_t seed = std::stoull(csv.Get(r, "seed"));
    SCOPED_TRACE("seed " + std::to_string(seed));
    env.Reset(seed, obs);
    const LunarLanderResetInfo& info = env.reset_info();
    for (int i = 0; i < 12; ++i) {
      EXPECT_EQ(info.height_raw[i], csv.Num(r, "height_raw_" + std::to_string(i))) << i;
    }
    for (int i = 0; i < 11; ++i) {
      EXPECT_EQ(info.smooth_y[i], csv.Num(r, "smooth_y_" + std::to_string(i))) << i;
    }
    EXPECT_EQ(info.force_x, csv.Num(r, "force_x"));
    EXPECT_EQ(info.force_y, csv.Num(r, "force_y"));
    // The reset observation comes out of one Box2D step; 2.4.1 solves the leg
    // joints differently (the legs start outside their limits), so it agrees
    // closely but not bit for bit. The angular velocity (obs 5) differs most,
    // by up to 0.3 % of its value.
    for (int i = 0; i < 8; ++i) {
      const double tol = i == 5 ? 1e-3 : 1e-4;
      EXPECT_NEAR(obs[i], csv.Num(r, "obs0_" + std::to_string(i)), tol) << "obs " << i;
    }
    EXPECT_NEAR(info.shaping, csv.Num(r, "shaping0"), 0.01);
  }
}

constexpr const char* kObsColumns[8] = {"obs0_x",     "obs1_y",      "obs2_vx",   "obs3_vy",
                                        "obs4_angle", "obs5_angvel", "obs6_leg0", "obs7_leg1"};

TEST(LunarLander, FirstTwentyHeuristicStepsMatchTrajectory) {
  const auto csv = testing::ReadReferenceCsv("traj_seed0.csv");
  ASSERT_GT(csv.rows.size(), 21u);
  LunarLander env;
  std::vector<float> obs(8);
  float action[2];
  env.Reset(0, obs);
  for (int step = 0; step <= 20; ++step) {
    SCOPED_TRACE("step " + std::to_string(step));
    for (int i = 0; i < 8; ++i)
      EXPECT_NEAR(obs[i], csv.Num(step, kObsColumns[i]), 1e-4) << kObsColumns[i];
    if (step == 20) break;
    LunarLanderHeuristic(obs, action);
    const StepResult r = env.Step(action, obs);
    EXPECT_NEAR(action[0], csv.Num(step + 1, "act0_main"), 1e-3);
    EXPECT_NEAR(action[1], csv.Num(step + 1, "act1_lateral"), 1e-3);
    EXPECT_NEAR(r.reward, csv.Num(step + 1, "reward"), 1e-2);
    EXPECT_FALSE(r.terminated);
  }
}

TEST(LunarLander, FirstTwentyConstantActionStepsMatchTrajectory) {
  const auto csv = testing::ReadReferenceCsv("traj_const_seed0.csv");
  ASSERT_GT(csv.rows.size(), 21u);
  LunarLander env;
  std::vector<float> obs(8);
  const float action[2] = {0.5f, 0.0f};
  env.Reset(0, obs);
  for (int step = 0; step <= 20; ++step) {
    SCOPED_TRACE("step " + std::to_string(step));
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(obs[i], csv.Num(step, kObsColumns[i]), 1e-4) << i;
    if (step < 20) env.Step(action, obs);
  }
}

TEST(LunarLander, RawBox2dStateFollowsReferenceBeforeTouchdown) {
  // Lander and leg poses against gym's raw Box2D state: this checks the leg
  // layout (which side legs[0] is on, reference angles, anchors), not only the
  // observation. Legs are looser: 2.4.1 solves their joints differently.
  const auto csv = testing::ReadReferenceCsv("traj_seed0_raw_box2d.csv");
  ASSERT_GT(csv.rows.size(), 101u);
  LunarLander env;
  std::vector<float> obs(8);
  float action[2];
  env.Reset(0, obs);
  for (int step = 0; step <= 100; ++step) {
    SCOPED_TRACE("step " + std::to_string(step));
    const LunarLanderState st = env.state();
    const double tol = step <= 20 ? 1e-4 : 1e-3;
    EXPECT_NEAR(st.lander_x, csv.Num(step, "lander_x"), tol);
    EXPECT_NEAR(st.lander_y, csv.Num(step, "lander_y"), tol);
    EXPECT_NEAR(st.lander_angle, csv.Num(step, "lander_angle"), tol);
    for (int leg = 0; leg < 2; ++leg) {
      const std::string p = "leg" + std::to_string(leg) + "_";
      EXPECT_NEAR(st.leg_x[leg], csv.Num(step, p + "x"), 10 * tol);
      EXPECT_NEAR(st.leg_y[leg], csv.Num(step, p + "y"), 10 * tol);
      EXPECT_NEAR(st.leg_angle[leg], csv.Num(step, p + "angle"), 10 * tol);
      EXPECT_EQ(st.leg_contact[leg], csv.Num(step, p + "contact") != 0);
    }
    EXPECT_TRUE(st.awake);
    EXPECT_NEAR(st.shaping, csv.Num(step, "shaping"), 100 * tol);
    LunarLanderHeuristic(obs, action);
    env.Step(action, obs);
  }
}

TEST(LunarLander, NonFiniteAndOutOfRangeActionsAreClipped) {
  // NaN fails both engine thresholds (engines off), as in numpy; 5 clips to 1.
  LunarLander a, b;
  std::vector<float> oa(8), ob(8);
  a.Reset(2, oa);
  b.Reset(2, ob);
  const float nan_action[2] = {std::nanf(""), std::nanf("")}, zero[2] = {0.0f, 0.0f};
  const float big[2] = {5.0f, -7.0f}, unit[2] = {1.0f, -1.0f};
  for (int t = 0; t < 10; ++t) {
    const StepResult ra = a.Step(nan_action, oa), rb = b.Step(zero, ob);
    EXPECT_EQ(oa, ob);
    EXPECT_EQ(ra.reward, rb.reward);
  }
  for (int t = 0; t < 10; ++t) {
    const StepResult ra = a.Step(big, oa), rb = b.Step(unit, ob);
    EXPECT_EQ(oa, ob);
    EXPECT_EQ(ra.reward, rb.reward);
    for (float v : oa) EXPECT_TRUE(std::isfinite(v));
  }
}

struct Stats {
  double mean = 0, std = 0;
  int landed = 0;
};

Stats Summarize(const std::vector<Episode>& eps) {
  Stats s;
  for (const auto& e : eps) {
    s.mean += e.ret;
    s.landed += e.end == END_LANDED;
  }
  s.mean /= eps.size();
  for (const auto& e : eps) s.std += (e.ret - s.mean) * (e.ret - s.mean);
  s.std = std::sqrt(s.std / (eps.size() - 1));
  return s;
}

double ReferenceMean(const std::string& file) {
  const auto csv = testing::ReadReferenceCsv(file);
  double sum = 0;
  for (size_t r = 0; r < csv.rows.size(); ++r) sum += csv.Num(r, "return");
  return csv.rows.empty() ? NAN : sum / csv.rows.size();
}

TEST(LunarLander, HeuristicStatisticsMatchReference) {
  const double ref_mean = ReferenceMean("heuristic_returns.csv");
  EXPECT_NEAR(ref_mean, 283.41, 0.01);
  LunarLander env;
  std::vector<Episode> eps;
  for (uint64_t seed = 0; seed < 100; ++seed)
    eps.push_back(RunEpisode(env, seed, Policy::kHeuristic));
  const Stats s = Summarize(eps);
  std::printf("heuristic seeds 0-99: mean %.2f std %.2f landed %d (reference %.2f)\n", s.mean,
              s.std, s.landed, ref_mean);
  EXPECT_NEAR(s.mean, ref_mean, 0.02 * std::fabs(ref_mean));
  EXPECT_GE(s.landed, 97);
}

TEST(LunarLander, RandomActionStatisticsMatchReference) {
  const double ref_mean = ReferenceMean("random_returns.csv");
  EXPECT_NEAR(ref_mean, -222.88, 0.01);
  LunarLander env;
  std::vector<Episode> eps;
  for (uint64_t seed = 0; seed < 100; ++seed) eps.push_back(RunEpisode(env, seed, Policy::kRandom));
  const Stats s = Summarize(eps);
  std::printf("random seeds 0-99: mean %.2f std %.2f landed %d (reference %.2f)\n", s.mean, s.std,
              s.landed, ref_mean);
  EXPECT_NEAR(s.mean, ref_mean, 0.05 * std::fabs(ref_mean));
}

TEST(LunarLander, SparseReturnEqualsDenseReturn) {
  LunarLander dense;
  LunarLander sparse(LunarLanderConfig{.sparse = true});
  EXPECT_EQ(sparse.spec().name, "lunar-lander-continuous-sparse");
  for (uint64_t seed = 0; seed < 20; ++seed) {
    for (Policy policy : {Policy::kHeuristic, Policy::kRandom}) {
      const Episode d = RunEpisode(dense, seed, policy);
      const Episode s = RunEpisode(sparse, seed, policy);
      ASSERT_EQ(d.length, s.length) << seed;
      EXPECT_EQ(d.end, s.end);
      EXPECT_NEAR(s.ret, d.ret, 1e-3) << seed;
      for (int t = 0; t + 1 < s.length; ++t) ASSERT_EQ(s.rewards[t], 0.0f) << seed << " " << t;
      EXPECT_NE(s.rewards.back(), 0.0f);
    }
  }
}

TEST(LunarLander, TimeLimitTruncates) {
  LunarLander env(LunarLanderConfig{.max_episode_steps = 30});
  std::vector<float> obs(8);
  env.Reset(3, obs);
  const float hover[2] = {0.0f, 0.0f};
  StepResult r;
  int steps = 0;
  do {
    r = env.Step(hover, obs);
    ++steps;
  } while (!r.terminated && !r.truncated);
  EXPECT_EQ(steps, 30);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.end, END_TIME_LIMIT);
}

TEST(LunarLander, EndReasonsMatchReferenceForMostSeeds) {
  const auto csv = testing::ReadReferenceCsv("random_returns.csv");
  LunarLander env;
  int agree = 0;
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    const uint64_t seed = std::stoull(csv.Get(r, "seed"));
    const Episode e = RunEpisode(env, seed, Policy::kRandom);
    const std::string& kind = csv.Get(r, "end_kind");
    const EndReason want = kind.starts_with("crash")    ? END_CRASHED
                           : kind.starts_with("landed") ? END_LANDED
                           : kind.starts_with("out")    ? END_OUT_OF_BOUNDS
                                                        : END_TIME_LIMIT;
    agree += e.end == want;
  }
  EXPECT_GE(agree, 80) << "of " << csv.rows.size();
}

TEST(LunarLander, InstancesShareNoState) {
  // Two envs stepped alternately give exactly what each gives alone.
  std::vector<Episode> alone;
  for (uint64_t seed : {4, 5}) {
    LunarLander env;
    alone.push_back(RunEpisode(env, seed, Policy::kHeuristic));
  }
  LunarLander a, b;
  std::vector<float> oa(8), ob(8);
  float act[2];
  a.Reset(4, oa);
  b.Reset(5, ob);
  Episode ea, eb;
  bool done_a = false, done_b = false;
  while (!done_a || !done_b) {
    if (!done_a) {
      LunarLanderHeuristic(oa, act);
      const StepResult r = a.Step(act, oa);
      ea.ret += r.reward, ++ea.length, done_a = r.terminated || r.truncated;
    }
    if (!done_b) {
      LunarLanderHeuristic(ob, act);
      const StepResult r = b.Step(act, ob);
      eb.ret += r.reward, ++eb.length, done_b = r.terminated || r.truncated;
    }
  }
  EXPECT_EQ(ea.ret, alone[0].ret);
  EXPECT_EQ(ea.length, alone[0].length);
  EXPECT_EQ(eb.ret, alone[1].ret);
  EXPECT_EQ(eb.length, alone[1].length);
  // Reusing one env across episodes gives the same as fresh envs (a fresh world per reset).
  LunarLander reused;
  RunEpisode(reused, 7, Policy::kRandom);
  const Episode again = RunEpisode(reused, 4, Policy::kHeuristic);
  EXPECT_EQ(again.ret, alone[0].ret);
  EXPECT_EQ(again.length, alone[0].length);
}

}  // namespace
}  // namespace col::envsim
