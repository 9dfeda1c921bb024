// The renderers draw each environment's state where the state says it is.
#include "envsim/render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <vector>

#include "envsim/expert.h"
#include "envsim/lunar_lander.h"
#include "envsim/quadrotor.h"
#include "envsim/render/lunar_lander_renderer.h"
#include "envsim/render/quadrotor_renderer.h"

namespace col::envsim {
namespace {

struct Rgb8 {
  int r, g, b;
};

Rgb8 PixelAt(const Image& image, double x, double y) {
  const int px = static_cast<int>(std::floor(x)), py = static_cast<int>(std::floor(y));
  EXPECT_TRUE(px >= 0 && px < image.width && py >= 0 && py < image.height) << px << "," << py;
  const uint8_t* p =
      image.at(std::clamp(px, 0, image.width - 1), std::clamp(py, 0, image.height - 1));
  return {p[0], p[1], p[2]};
}

::testing::AssertionResult Near(const Rgb8& got, const Rgb8& want, int tolerance = 3) {
  if (std::abs(got.r - want.r) <= tolerance && std::abs(got.g - want.g) <= tolerance &&
      std::abs(got.b - want.b) <= tolerance) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "pixel (" << got.r << ", " << got.g << ", " << got.b << "), expected (" << want.r
         << ", " << want.g << ", " << want.b << ")";
}

// gym's colours, 0-255.
constexpr Rgb8 kLanderPurple{128, 102, 230};
constexpr Rgb8 kBlackSky{0, 0, 0};
constexpr Rgb8 kWhiteGround{255, 255, 255};
constexpr Rgb8 kFlagYellow{204, 204, 0};
constexpr double kS = kLanderPixelsPerMetre;

// A world point (metres) as viewport pixel coordinates.
void ToPixel(double wx, double wy, double* px, double* py) {
  *px = wx * kS;
  *py = kLanderViewportHeight - wy * kS;
}

// The pixel of a point given in the lander body's own pixels (gym's LANDER_POLY units).
void BodyPixel(const LunarLanderState& st, double lx, double ly, double* px, double* py) {
  const double c = std::cos(st.lander_angle), s = std::sin(st.lander_angle);
  ToPixel(st.lander_x + (c * lx - s * ly) / kS, st.lander_y + (s * lx + c * ly) / kS, px, py);
}

class LanderFrame : public ::testing::Test {
 protected:
  // Resets seed 3 and flies the heuristic for `steps` steps.
  void Fly(int steps) {
    env_.Reset(3, obs_);
    auto expert = MakeExpert(kLunarLanderName, "heuristic");
    ASSERT_TRUE(expert.ok());
    (*expert)->Reset(3);
    for (int i = 0; i < steps; ++i) {
      (*expert)->Act(obs_, action_);
      const StepResult r = env_.Step(action_, obs_);
      ASSERT_FALSE(r.terminated || r.truncated) << "episode ended at step " << i;
    }
  }
  Image Draw(std::vector<float> action) {
    auto renderer = MakeRenderer(kLunarLanderName);
    EXPECT_TRUE(renderer.ok()) << renderer.status().ToString();
    HeadsUp hud;
    hud.step = env_.state().steps;
    hud.action = std::move(action);
    Image image;
    const Status s = (*renderer)->Render(env_, hud, &image);
    EXPECT_TRUE(s.ok()) << s.ToString();
    return image;
  }

  LunarLander env_;
  std::vector<float> obs_ = std::vector<float>(8), action_ = std::vector<float>(2);
};

TEST_F(LanderFrame, BodyAndLegsAreWhereTheStateSaysAndTheSkyElsewhere) {
  Fly(40);
  const Image image = Draw({-1.0f, 0.0f});
  ASSERT_EQ(image.width, 600);
  ASSERT_EQ(image.height, 400);
  const LunarLanderState st = env_.state();
  double px, py;
  BodyPixel(st, 0, 5, &px, &py);  // inside the hull, away from its outline
  EXPECT_TRUE(Near(PixelAt(image, px, py), kLanderPurple)) << "hull at " << px << "," << py;
  BodyPixel(st, 8, 0, &px, &py);
  EXPECT_TRUE(Near(PixelAt(image, px, py), kLanderPurple)) << "hull at " << px << "," << py;
  for (int i = 0; i < 2; ++i) {
    ToPixel(st.leg_x[i], st.leg_y[i], &px, &py);  // the leg's centre (its box is 4 x 16 px)
    EXPECT_TRUE(Near(PixelAt(image, px, py), kLanderPurple, 40)) << "leg " << i;
  }
  // The sky: 2.5 m above and beside the lander (above the terrain there).
  for (const double dx : {-2.5, 2.5}) {
    ToPixel(st.lander_x + dx, st.lander_y + 2.5, &px, &py);
    if (py < 0) ToPixel(st.lander_x + dx, st.lander_y - 1.5, &px, &py);
    EXPECT_TRUE(Near(PixelAt(image, px, py), kBlackSky)) << "sky at " << px << "," << py;
  }
  // The pad between its flags is ground, its flags yellow on their poles.
  ToPixel(10.0, 13.333333 / 4 - 0.3, &px, &py);
  EXPECT_TRUE(Near(PixelAt(image, px, py), kWhiteGround));
  for (const double flag_x : {8.0, 12.0}) {
    ToPixel(flag_x + 8 / kS, 13.333333 / 4 + 45 / kS, &px, &py);
    EXPECT_TRUE(Near(PixelAt(image, px, py), kFlagYellow, 20)) << "flag at x " << flag_x;
  }
}

TEST_F(LanderFrame, TerrainFollowsTheResetHeights) {
  Fly(1);
  const Image image = Draw({});
  const LunarLanderResetInfo& reset = env_.reset_info();
  for (int i = 0; i < 11; ++i) {
    // chunk_x[i] = 2i, moved inside the viewport at the ends; the surface is linear between.
    const double x = std::clamp(2.0 * i, 0.2, 19.8);
    const int j = std::min(static_cast<int>(x / 2.0), 9);
    const double t = x / 2.0 - j;
    const double y = reset.smooth_y[j] + t * (reset.smooth_y[j + 1] - reset.smooth_y[j]);
    double px, py;
    ToPixel(x, y - 0.2, &px, &py);
    EXPECT_TRUE(Near(PixelAt(image, px, py), kWhiteGround)) << "below vertex " << i;
    ToPixel(x, y + 0.2, &px, &py);
    if (std::abs(x - 10.0) > 2.5) {  // the lander flies above the pad
      EXPECT_TRUE(Near(PixelAt(image, px, py), kBlackSky)) << "above vertex " << i;
    }
  }
}

// Reddish pixels along the main engine's axis below the hull, from its outline on.
int FlameLength(const Image& image, const LunarLanderState& st) {
  int n = 0;
  for (int d = 12; d < 60; ++d) {  // the hull ends at -10 px, its outline at -11
    double px, py;
    BodyPixel(st, 0, -d, &px, &py);
    if (py < 0 || py >= image.height) break;
    const Rgb8 p = PixelAt(image, px, py);
    if (!(p.r > 150 && p.g < 170 && p.b < 170)) break;
    ++n;
  }
  return n;
}

TEST_F(LanderFrame, MainEngineFlameGrowsWithThrottleAndIsAbsentWhenOff) {
  Fly(30);
  const LunarLanderState st = env_.state();
  const int off = FlameLength(Draw({-1.0f, 0.0f}), st);
  const int half = FlameLength(Draw({0.01f, 0.0f}), st);
  const int full = FlameLength(Draw({1.0f, 0.0f}), st);
  EXPECT_EQ(off, 0);
  EXPECT_GT(half, 3);
  EXPECT_GT(full, half + 5) << "half " << half << " full " << full;
}

TEST_F(LanderFrame, SideEngineFlameIsOnTheSideGymFiresIt) {
  Fly(30);
  const LunarLanderState st = env_.state();
  // a1 < -0.5: gym's "left" engine, whose particles leave the right side (+x).
  for (const float a1 : {-1.0f, 1.0f}) {
    const Image image = Draw({-1.0f, a1});
    const double side = a1 < 0 ? 1.0 : -1.0;
    double px, py;
    BodyPixel(st, side * 21, 14, &px, &py);
    const Rgb8 p = PixelAt(image, px, py);
    EXPECT_TRUE(p.r > 150 && p.g < 170) << "a1 " << a1 << ": " << p.r << "," << p.g << "," << p.b;
    BodyPixel(st, -side * 21, 14, &px, &py);
    EXPECT_TRUE(Near(PixelAt(image, px, py), kBlackSky)) << "a1 " << a1 << " other side";
  }
}

TEST(RendererRegistry, UnknownEnvironmentAndWrongKindAreErrors) {
  auto none = MakeRenderer("cartpole");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_NE(none.status().message().find("quadrotor-landing"), std::string::npos);

  auto lander = MakeRenderer(kLunarLanderSparseName);
  ASSERT_TRUE(lander.ok());
  QuadrotorLanding quad;
  std::vector<float> obs(kQuadrotorObsDim);
  quad.Reset(0, obs);
  Image image;
  EXPECT_EQ((*lander)->Render(quad, {}, &image).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ((*lander)->frames_per_second(), 50.0);
  auto quad_renderer = MakeRenderer(kQuadrotorLandingName);
  ASSERT_TRUE(quad_renderer.ok());
  EXPECT_EQ((*quad_renderer)->frames_per_second(), 10.0);
}

TEST(HeadsUp, LineShowsStepReturnAndAction) {
  HeadsUp hud;
  hud.step = 12;
  hud.episode_return = -3.414;
  hud.action = {0.5f, -1.0f};
  hud.note = "paused";
  EXPECT_EQ(HeadsUpText(hud), "step 12  return -3.41  action [+0.50 -1.00]  paused");
  EXPECT_EQ(HeadsUpText({}), "step 0  return 0.00  action -");
}

constexpr Rgb8 kPadGrey{56, 56, 61};
constexpr Rgb8 kVehicleFrame{26, 26, 31};
constexpr Rgb8 kDetectionGreen{26, 255, 64};

class QuadrotorFrame : public ::testing::Test {
 protected:
  void Reset(uint64_t seed) { env_.Reset(seed, obs_); }
  Image Draw() {
    auto renderer = MakeRenderer(kQuadrotorLandingName);
    EXPECT_TRUE(renderer.ok());
    Image image;
    const Status s = (*renderer)->Render(env_, {}, &image);
    EXPECT_TRUE(s.ok()) << s.ToString();
    return image;
  }
  QuadrotorLanding env_;
  std::vector<float> obs_ = std::vector<float>(kQuadrotorObsDim);
};

TEST_F(QuadrotorFrame, TopViewHasThePadAtTheOriginAndTheVehicleAtItsPosition) {
  Reset(5);
  const QuadrotorState s = env_.state();
  ASSERT_GT(std::hypot(s.pos[0], s.pos[1]), 1.0) << "seed 5 starts off the pad";
  const Image image = Draw();
  ASSERT_EQ(image.width, kQuadrotorFrameWidth);
  ASSERT_EQ(image.height, kQuadrotorFrameHeight);
  const double c = kQuadrotorTopViewSize / 2.0, k = kQuadrotorTopPixelsPerMetre;
  // Inside the pad, off its "H" (legs at x = +-0.25 m, |y| <= 0.35 m).
  EXPECT_TRUE(Near(PixelAt(image, c + 0.5, c - 0.55 * k), kPadGrey));
  EXPECT_TRUE(Near(PixelAt(image, c + 0.5, c + 0.55 * k), kPadGrey));
  // The vehicle's centre (where its arms cross) at (x, y).
  EXPECT_TRUE(Near(PixelAt(image, c + k * s.pos[0], c - k * s.pos[1]), kVehicleFrame, 12));
  // Its front rotors are red: body (+0.177, +-0.177) m at yaw 0 after Reset.
  const Rgb8 front = PixelAt(image, c + k * (s.pos[0] + 0.177), c - k * (s.pos[1] + 0.177));
  EXPECT_GT(front.r, 200);
  EXPECT_LT(front.g, 80);
}

TEST_F(QuadrotorFrame, CameraShowsThePadWhereTheObservationDetectsIt) {
  Reset(5);
  ASSERT_GT(obs_[kObsPadRadius], 5.0f) << "seed 5 sees the pad";
  const Image image = Draw();
  const double cx = kQuadrotorCameraX + obs_[kObsPadCx], cy = kQuadrotorCameraY + obs_[kObsPadCy];
  const double r = obs_[kObsPadRadius];
  // The detection's crosshair is drawn on the observed centre.
  EXPECT_TRUE(Near(PixelAt(image, cx + 5, cy), kDetectionGreen, 60));
  // Most of the detected disc is the pad's grey; outside it is ground.
  int pad = 0, total = 0;
  for (double dy = -0.7 * r; dy <= 0.7 * r; dy += 1.0) {
    for (double dx = -0.7 * r; dx <= 0.7 * r; dx += 1.0) {
      if (dx * dx + dy * dy > 0.49 * r * r) continue;
      ++total;
      pad += Near(PixelAt(image, cx + dx, cy + dy), kPadGrey, 10);
    }
  }
  EXPECT_GT(pad, total / 2) << pad << " of " << total;
  const Rgb8 outside = PixelAt(image, cx + 1.6 * r, cy);
  EXPECT_GT(outside.g, outside.r) << "ground is green";
}

TEST_F(QuadrotorFrame, SideViewShowsTheAltitude) {
  Reset(5);
  const QuadrotorState s = env_.state();
  const Image image = Draw();
  const double x =
      kQuadrotorSideX + kQuadrotorSideWidth / 2.0 + kQuadrotorSidePixelsPerMetre * s.pos[0];
  const double z =
      kQuadrotorSideY + kQuadrotorSideGroundY - kQuadrotorSidePixelsPerMetre * (s.pos[2] + 0.08);
  EXPECT_TRUE(Near(PixelAt(image, x, z), kVehicleFrame, 30));
  // Sky well above the vehicle, the pad's mark on the ground below the origin.
  const Rgb8 sky = PixelAt(image, x, z - 40);
  EXPECT_GT(sky.b, 200);
  const Rgb8 pad = PixelAt(image, kQuadrotorSideX + kQuadrotorSideWidth / 2.0,
                           kQuadrotorSideY + kQuadrotorSideGroundY - 2);
  EXPECT_GT(pad.r, 200);
  EXPECT_GT(pad.g, 180);
  EXPECT_LT(pad.b, 80);
}

TEST_F(QuadrotorFrame, GustArrowPointsWithTheGust) {
  Reset(5);
  std::vector<float> zero(kQuadrotorActionDim, 0.0f);
  // Step until a gust with a lateral component acts.
  for (int i = 0; i < 200; ++i) {
    env_.Step(zero, obs_);
    const QuadrotorGust& g = env_.gust();
    if (g.active && g.step >= 3 && (g.direction[0] != 0 || g.direction[1] != 0)) break;
  }
  const QuadrotorGust& g = env_.gust();
  ASSERT_TRUE(g.active);
  const QuadrotorState s = env_.state();
  const double speed = env_.config().lateral_speed;
  const double yaw = s.yaw;
  const double vx = std::cos(yaw) * speed * g.value[1] - std::sin(yaw) * speed * g.value[0];
  const double vy = std::sin(yaw) * speed * g.value[1] + std::cos(yaw) * speed * g.value[0];
  ASSERT_GT(std::hypot(vx, vy), 0.3);
  const Image image = Draw();
  const double c = kQuadrotorTopViewSize / 2.0, k = kQuadrotorTopPixelsPerMetre;
  // 70 % along the arrow (60 px per m/s from the vehicle) the pixel is the arrow's cyan.
  const double ax = c + k * s.pos[0] + 0.7 * 60 * vx, ay = c - k * s.pos[1] - 0.7 * 60 * vy;
  const Rgb8 p = PixelAt(image, ax, ay);
  EXPECT_GT(p.b, 200) << p.r << "," << p.g << "," << p.b;
  EXPECT_GT(p.g, 150);
  EXPECT_LT(p.r, 100);
}

}  // namespace
}  // namespace col::envsim
