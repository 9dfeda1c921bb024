// quadrotor-landing: spec, start distribution, determinism, gust statistics, the
// camera features, vehicle response, every end condition and the time limit.
#include "envsim/quadrotor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <vector>

namespace col::envsim {
namespace {

using Obs = std::array<float, kQuadrotorObsDim>;
using Action = std::array<float, kQuadrotorActionDim>;

QuadrotorConfig Calm() {
  QuadrotorConfig c;
  c.gust_start_probability = 0.0;
  return c;
}

// Steps with a constant action until the episode ends or `max_steps` pass.
struct HoldResult {
  int steps = 0;
  StepResult last;
  Obs obs{};
};
HoldResult Hold(QuadrotorLanding& env, uint64_t seed, Action action, int max_steps = 100000) {
  HoldResult run;
  env.Reset(seed, run.obs);
  while (run.steps < max_steps) {
    run.last = env.Step(action, run.obs);
    ++run.steps;
    if (run.last.terminated || run.last.truncated) break;
  }
  return run;
}

TEST(QuadrotorLanding, Spec) {
  QuadrotorLanding env;
  const EnvironmentSpec& s = env.spec();
  EXPECT_EQ(s.name, "quadrotor-landing");
  EXPECT_EQ(s.obs_dim, 15);
  EXPECT_EQ(s.action_dim, 4);
  EXPECT_EQ(s.max_episode_steps, 500);
  EXPECT_EQ(s.action_low, std::vector<float>(4, -1.0f));
  EXPECT_EQ(s.action_high, std::vector<float>(4, 1.0f));
  EXPECT_TRUE(EnvironmentSpec::FromProto(s.ToProto()).ok());
  EXPECT_EQ(MakeQuadrotorLanding()->spec().name, "quadrotor-landing");
}

TEST(QuadrotorLanding, ConfigValidationNamesTheField) {
  EXPECT_TRUE(ValidateQuadrotorConfig(QuadrotorConfig{}).ok());
  QuadrotorConfig c;
  c.velocity_tau = 0.0;
  Status s = ValidateQuadrotorConfig(c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("velocity_tau"), std::string::npos) << s.message();
  c = QuadrotorConfig{};
  c.gust_min_steps = 9;
  c.gust_max_steps = 4;
  s = ValidateQuadrotorConfig(c);
  EXPECT_NE(s.message().find("gust_min_steps"), std::string::npos) << s.message();
  c = QuadrotorConfig{};
  c.gust_start_probability = 1.5;
  EXPECT_FALSE(ValidateQuadrotorConfig(c).ok());
  c = QuadrotorConfig{};
  c.start_height = 20.0;
  EXPECT_NE(ValidateQuadrotorConfig(c).message().find("ceiling"), std::string::npos);
}

TEST(QuadrotorLanding, StartsInTheDocumentedBoxAndSeesThePad) {
  QuadrotorLanding env;
  const QuadrotorConfig& c = env.config();
  double min_x = 9, max_x = -9, min_y = 9, max_y = -9;
  for (uint64_t seed = 0; seed < 500; ++seed) {
    Obs o;
    env.Reset(seed, o);
    ASSERT_LE(std::abs(o[kObsX]), 1.0f);
    ASSERT_LE(std::abs(o[kObsY]), 2.0f);
    ASSERT_FLOAT_EQ(o[kObsZ], 6.0f);
    for (int i = kObsPitch; i <= kObsYawRate; ++i) ASSERT_EQ(o[i], 0.0f) << i;
    ASSERT_GT(o[kObsPadRadius], 0.0f) << "seed " << seed;
    EXPECT_NEAR(o[kObsPadRadius], c.camera.focal_px * c.pad_radius / (6.0 + c.camera_height), 1e-3);
    min_x = std::min<double>(min_x, o[kObsX]);
    max_x = std::max<double>(max_x, o[kObsX]);
    min_y = std::min<double>(min_y, o[kObsY]);
    max_y = std::max<double>(max_y, o[kObsY]);
  }
  EXPECT_LT(min_x, -0.9);
  EXPECT_GT(max_x, 0.9);
  EXPECT_LT(min_y, -1.8);
  EXPECT_GT(max_y, 1.8);
}

TEST(QuadrotorLanding, DeterministicPerSeed) {
  auto trajectory = [](uint64_t seed) {
    QuadrotorLanding env;
    Obs o;
    env.Reset(seed, o);
    std::vector<float> all(o.begin(), o.end());
    for (int t = 0; t < 200; ++t) {
      const float a = static_cast<float>(std::sin(0.1 * t));
      const StepResult r = env.Step(Action{0.3f * a, -0.2f * a, -0.2f, 0.1f * a}, o);
      all.insert(all.end(), o.begin(), o.end());
      all.push_back(r.reward);
      if (r.terminated || r.truncated) break;
    }
    return all;
  };
  EXPECT_EQ(trajectory(42), trajectory(42));
  EXPECT_NE(trajectory(42), trajectory(43));
  // Two instances do not share state: interleaving them changes nothing.
  QuadrotorLanding a, b;
  Obs oa, ob;
  a.Reset(5, oa);
  b.Reset(5, ob);
  for (int t = 0; t < 50; ++t) {
    a.Step(Action{0.1f, 0.1f, 0, 0}, oa);
    b.Step(Action{0.1f, 0.1f, 0, 0}, ob);
    ASSERT_EQ(oa, ob) << t;
  }
}

TEST(QuadrotorLanding, GustStatisticsMatchTheModel) {
  QuadrotorConfig c;
  c.ceiling = 1e9;  // keep episodes running: only gusts are measured
  c.max_episode_steps = 1000000;
  c.start_height = 1000.0;
  c.unstable_yaw_rate_deg = 1e9;
  QuadrotorLanding env(c);
  Obs o;
  env.Reset(1, o);
  const int kSteps = 40000;
  int active_steps = 0, gusts = 0;
  double length_sum = 0;
  std::map<int, int> lengths, directions;
  int expected_k = 0;
  double max_value = 0;
  for (int t = 0; t < kSteps; ++t) {
    const StepResult r = env.Step(Action{0, 0, 0, 0}, o);
    ASSERT_FALSE(r.terminated || r.truncated);
    const QuadrotorGust& g = env.gust();
    if (!g.active) {
      ASSERT_EQ(expected_k, 0) << "a gust ended early at step " << t;
      for (double v : g.value) ASSERT_EQ(v, 0.0);
      continue;
    }
    ++active_steps;
    if (g.step == 1) {
      ASSERT_EQ(expected_k, 0) << "a new gust started inside another at step " << t;
      ++gusts;
      length_sum += g.length;
      ++lengths[g.length];
      for (int d : g.direction) ++directions[d];
    }
    ASSERT_EQ(g.step, expected_k + 1);
    expected_k = g.step == g.length ? 0 : g.step;
    const double m = 0.25 * (1.0 - std::cos(std::numbers::pi * g.step / g.length));
    for (int i = 0; i < 4; ++i) {
      ASSERT_DOUBLE_EQ(g.value[i], m * g.direction[i]);
      max_value = std::max(max_value, std::abs(g.value[i]));
    }
  }
  ASSERT_GT(gusts, 3000);
  // Lengths are uniform on 5..15 (mean 10), directions uniform on {-1, 0, 1}.
  EXPECT_EQ(lengths.begin()->first, 5);
  EXPECT_EQ(lengths.rbegin()->first, 15);
  EXPECT_EQ(lengths.size(), 11u);
  EXPECT_NEAR(length_sum / gusts, 10.0, 0.25);
  for (int d = -1; d <= 1; ++d) {
    EXPECT_NEAR(directions[d] / (4.0 * gusts), 1.0 / 3.0, 0.02) << d;
  }
  EXPECT_EQ(directions.size(), 3u);
  EXPECT_NEAR(max_value, 0.5, 1e-9);  // 0.25 (1 - cos pi) on a gust's last step
  // A gust of mean 10 steps, then a geometric wait with mean (1 - p) / p = 0.54
  // idle steps: active 10 / 10.54 = 0.949 of the time.
  EXPECT_NEAR(static_cast<double>(active_steps) / kSteps, 10.0 / (10.0 + 0.35 / 0.65), 0.01);
  EXPECT_EQ(env.gust().started, gusts);
}

TEST(QuadrotorLanding, GustsPushTheVehicle) {
  QuadrotorConfig c;
  c.gust_on_yaw = false;
  QuadrotorLanding gusty(c), calm(Calm());
  // Hovering with zero action: only the wind moves the vehicle.
  const HoldResult g = Hold(gusty, 3, Action{0, 0, 0, 0}, 60);
  const HoldResult q = Hold(calm, 3, Action{0, 0, 0, 0}, 60);
  EXPECT_FLOAT_EQ(q.obs[kObsZ], 6.0f);
  EXPECT_FLOAT_EQ(q.obs[kObsVx], 0.0f);
  EXPECT_GT(std::hypot(g.obs[kObsX] - q.obs[kObsX], g.obs[kObsY] - q.obs[kObsY]), 0.3);
  EXPECT_FLOAT_EQ(g.obs[kObsYaw], 0.0f);  // no yaw gust when gust_on_yaw is false
}

TEST(QuadrotorLanding, CameraSeesThePadWhereItIs) {
  QuadrotorConfig c = Calm();
  c.start_x_range = 0.0;
  c.start_y_range = 0.0;
  QuadrotorLanding env(c);
  Obs o;
  env.Reset(0, o);
  // Straight above: image centre, radius f R / depth.
  EXPECT_FLOAT_EQ(o[kObsPadCx], 160.0f);
  EXPECT_FLOAT_EQ(o[kObsPadCy], 120.0f);
  EXPECT_NEAR(o[kObsPadRadius], 160.0 * 0.75 / 6.1, 1e-4);

  // Fly forward (+x): the pad falls behind, to the bottom of the image.
  for (int t = 0; t < 15; ++t) env.Step(Action{0, 0.5f, 0, 0}, o);
  EXPECT_GT(o[kObsX], 1.0f);
  EXPECT_GT(o[kObsPadCy], 130.0f);
  EXPECT_NEAR(o[kObsPadCx], 160.0f, 0.5f);

  // Fly left (+y): the pad moves to the right of the image.
  env.Reset(0, o);
  for (int t = 0; t < 15; ++t) env.Step(Action{0.5f, 0, 0, 0}, o);
  EXPECT_GT(o[kObsY], 1.0f);
  EXPECT_GT(o[kObsPadCx], 170.0f);
  EXPECT_NEAR(o[kObsPadCy], 120.0f, 0.5f);
}

TEST(QuadrotorLanding, PadOutOfViewGivesZeros) {
  QuadrotorLanding env(Calm());
  Obs o;
  env.Reset(0, o);
  ASSERT_GT(o[kObsPadRadius], 0.0f);
  bool lost = false;
  for (int t = 0; t < 60 && !lost; ++t) {
    env.Step(Action{0, 1.0f, 0, 0}, o);  // 2.5 m/s forward at 6 m
    if (o[kObsPadRadius] == 0.0f) {
      lost = true;
      EXPECT_EQ(o[kObsPadCx], 0.0f);
      EXPECT_EQ(o[kObsPadCy], 0.0f);
      // The pad is behind the lower image edge: x beyond depth * (120 / 160).
      EXPECT_GT(o[kObsX], 0.7f * o[kObsZ]);
    } else {
      EXPECT_GE(o[kObsPadCx], 0.0f);
      EXPECT_LT(o[kObsPadCx], 320.0f);
      EXPECT_GE(o[kObsPadCy], 0.0f);
      EXPECT_LT(o[kObsPadCy], 240.0f);
    }
  }
  EXPECT_TRUE(lost);
}

TEST(QuadrotorLanding, NormalizedCameraFeatures) {
  QuadrotorConfig c = Calm();
  c.normalized_camera = true;
  c.start_x_range = 0.0;
  c.start_y_range = 0.0;
  QuadrotorLanding env(c);
  Obs o;
  env.Reset(0, o);
  EXPECT_FLOAT_EQ(o[kObsPadCx], 0.0f);
  EXPECT_FLOAT_EQ(o[kObsPadCy], 0.0f);
  EXPECT_NEAR(o[kObsPadRadius], 0.75 / 6.1, 1e-5);
}

TEST(QuadrotorLanding, TracksVelocityCommandsInTheYawFrame) {
  QuadrotorLanding env(Calm());
  Obs o;
  env.Reset(0, o);
  env.Step(Action{0, 0.4f, 0, 0}, o);
  EXPECT_GT(o[kObsPitch], 0.05f);  // tilts toward the acceleration
  EXPECT_GT(o[kObsPitchRate], 0.0f);
  for (int t = 0; t < 30; ++t) env.Step(Action{0, 0.4f, 0, 0}, o);
  EXPECT_NEAR(o[kObsVx], 1.0f, 1e-3);  // 2.5 m/s x 0.4
  EXPECT_NEAR(o[kObsVy], 0.0f, 1e-6);
  EXPECT_NEAR(o[kObsPitch], 0.0f, 1e-3);  // steady speed, level again

  // Yaw 90 deg left at 25 deg/s, then "forward" is world +y.
  env.Reset(0, o);
  int t = 0;
  while (o[kObsYaw] < std::numbers::pi / 2 - 0.01 && t++ < 100) {
    env.Step(Action{0, 0, 0, std::clamp((1.5708f - o[kObsYaw]) * 3.0f, 0.0f, 1.0f)}, o);
  }
  EXPECT_NEAR(o[kObsYawRate], 0.0f, 0.05f);
  EXPECT_LE(o[kObsYawRate], 25.0f * std::numbers::pi / 180 + 1e-4);
  for (int k = 0; k < 30; ++k) env.Step(Action{0, 0.4f, 0, 0}, o);
  const float yaw = o[kObsYaw];
  EXPECT_NEAR(o[kObsVx], std::cos(yaw), 0.02);
  EXPECT_NEAR(o[kObsVy], std::sin(yaw), 0.02);
  EXPECT_GT(o[kObsVy], 0.95f);
}

TEST(QuadrotorLanding, AltitudeSetPointMovesByAFifthPerStep) {
  QuadrotorLanding env(Calm());
  Obs o;
  env.Reset(0, o);
  env.Step(Action{0, 0, 1.0f, 0}, o);
  EXPECT_DOUBLE_EQ(env.altitude_setpoint(), 6.2);
  env.Step(Action{0, 0, -0.5f, 0}, o);
  EXPECT_NEAR(env.altitude_setpoint(), 6.1, 1e-12);
  for (int t = 0; t < 60; ++t) env.Step(Action{0, 0, 0, 0}, o);
  EXPECT_NEAR(o[kObsZ], 6.1f, 1e-3);  // holds the new set-point
}

TEST(QuadrotorLanding, ActionsAreClipped) {
  QuadrotorLanding a(Calm()), b(Calm());
  const HoldResult ra = Hold(a, 9, Action{5, -7, 0.5f, 3}, 20);
  const HoldResult rb = Hold(b, 9, Action{1, -1, 0.5f, 1}, 20);
  EXPECT_EQ(ra.obs, rb.obs);
}

TEST(QuadrotorLanding, TruncatedAtTheTimeLimit) {
  QuadrotorLanding env(Calm());
  Obs o;
  env.Reset(11, o);
  const double d2 = o[kObsX] * o[kObsX] + o[kObsY] * o[kObsY] + 36.0;
  for (int t = 1; t <= 500; ++t) {
    const StepResult r = env.Step(Action{0, 0, 0, 0}, o);
    ASSERT_FALSE(r.terminated) << t;
    if (t < 500) {
      ASSERT_FALSE(r.truncated) << t;
      ASSERT_EQ(r.reward, 0.0f);
      ASSERT_EQ(r.end, END_UNSPECIFIED);
    } else {
      EXPECT_TRUE(r.truncated);
      EXPECT_EQ(r.end, END_TIME_LIMIT);
      EXPECT_NEAR(r.reward, 1.0 / (1.0 + d2), 1e-5);
    }
  }
}

TEST(QuadrotorLanding, GentleDescentLands) {
  QuadrotorConfig c = Calm();
  c.start_x_range = 0.0;
  c.start_y_range = 0.0;
  QuadrotorLanding env(c);
  const HoldResult r = Hold(env, 0, Action{0, 0, -0.25f, 0});  // 0.5 m/s down
  EXPECT_TRUE(r.last.terminated);
  EXPECT_EQ(r.last.end, END_LANDED);
  EXPECT_EQ(r.obs[kObsZ], 0.0f);
  EXPECT_NEAR(r.last.reward, 1.0f, 1e-6);
}

TEST(QuadrotorLanding, FastDescentCrashesButScoresByDistance) {
  QuadrotorLanding env(Calm());
  const HoldResult r = Hold(env, 4, Action{0, 0, -1.0f, 0});  // 2 m/s down
  EXPECT_TRUE(r.last.terminated);
  EXPECT_EQ(r.last.end, END_CRASHED);
  EXPECT_LT(r.obs[kObsVz], -1.0f);
  const double d2 = r.obs[kObsX] * r.obs[kObsX] + r.obs[kObsY] * r.obs[kObsY];
  EXPECT_NEAR(r.last.reward, 1.0 / (1.0 + d2), 1e-5);
}

TEST(QuadrotorLanding, TiltedTouchdownCrashes) {
  QuadrotorConfig c = Calm();
  c.start_height = 0.3;
  QuadrotorLanding env(c);
  // Full-speed sideways while sinking slowly: touches down fast and tilted.
  const HoldResult r = Hold(env, 2, Action{1.0f, 1.0f, -0.5f, 0});
  EXPECT_EQ(r.last.end, END_CRASHED);
}

TEST(QuadrotorLanding, ClimbingTooHighIsOutOfBounds) {
  QuadrotorLanding env(Calm());
  const HoldResult r = Hold(env, 0, Action{0, 0, 1.0f, 0});
  EXPECT_TRUE(r.last.terminated);
  EXPECT_EQ(r.last.end, END_OUT_OF_BOUNDS);
  EXPECT_GT(r.obs[kObsZ], 12.0f);
  EXPECT_GT(r.last.reward, 0.0f);
  EXPECT_LT(r.last.reward, 1.0f / (1.0f + 144.0f));
}

TEST(QuadrotorLanding, ExcessiveYawRateIsUnstable) {
  QuadrotorConfig c = Calm();
  QuadrotorLanding calm(c);
  // 25 deg/s commanded stays under the 35 deg/s limit without wind ...
  const HoldResult ok = Hold(calm, 0, Action{0, 0, 0, 1.0f}, 100);
  EXPECT_FALSE(ok.last.terminated);
  // ... a yaw gust on top of a full command can exceed it.
  c.gust_start_probability = 0.65;
  QuadrotorLanding gusty(c);
  int unstable = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    unstable += Hold(gusty, seed, Action{0, 0, 0, 1.0f}).last.end == END_UNSTABLE ? 1 : 0;
  }
  EXPECT_GT(unstable, 10);
}

TEST(QuadrotorLanding, InvariantsUnderRandomActions) {
  QuadrotorLanding env;
  const double max_tilt = 35.0 * std::numbers::pi / 180.0 + 1e-6;
  uint64_t x = 12345;
  auto next = [&x] {  // LCG in [-1, 1]
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<float>((x >> 40) * 0x1.0p-24 * 2.0 - 1.0);
  };
  std::map<int, int> ends;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    Obs o;
    env.Reset(seed, o);
    for (int t = 1;; ++t) {
      const StepResult r = env.Step(Action{next(), next(), next(), next()}, o);
      for (float v : o) ASSERT_TRUE(std::isfinite(v));
      ASSERT_LE(std::abs(o[kObsPitch]), max_tilt);
      ASSERT_LE(std::abs(o[kObsRoll]), max_tilt);
      ASSERT_LE(std::abs(o[kObsYaw]), std::numbers::pi + 1e-6);
      ASSERT_GE(o[kObsZ], 0.0f);
      ASSERT_GE(o[kObsPadRadius], 0.0f);
      ASSERT_FALSE(r.terminated && r.truncated);
      ASSERT_LE(t, 500);
      if (r.terminated || r.truncated) {
        ASSERT_GT(r.reward, 0.0f);
        ASSERT_LE(r.reward, 1.0f);
        ASSERT_NE(r.end, END_UNSPECIFIED);
        ++ends[r.end];
        break;
      }
      ASSERT_EQ(r.reward, 0.0f);
    }
  }
  // Random actions average out to a hover: most episodes run to the time limit.
  EXPECT_GT(ends[END_TIME_LIMIT] + ends[END_CRASHED] + ends[END_LANDED], 100);
}

}  // namespace
}  // namespace col::envsim
