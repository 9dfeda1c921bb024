// The key and stick maps of controls.h, as docs/pilot.md documents them.
#include "actors/pilot/controls.h"

#include <gtest/gtest.h>

#include <vector>

namespace col::pilot {
namespace {

std::vector<float> Keys(ControlScheme scheme, HeldKeys keys) {
  std::vector<float> a(scheme == ControlScheme::kLander ? 2 : 4);
  KeyboardAction(scheme, keys, a);
  return a;
}

TEST(Controls, LanderKeys) {
  EXPECT_EQ(Keys(ControlScheme::kLander, {}), (std::vector<float>{-1, 0}))
      << "nothing held: engines off";
  EXPECT_EQ(Keys(ControlScheme::kLander, {.up = true}), (std::vector<float>{1, 0}));
  EXPECT_EQ(Keys(ControlScheme::kLander, {.left = true}), (std::vector<float>{-1, -1}));
  EXPECT_EQ(Keys(ControlScheme::kLander, {.up = true, .right = true}), (std::vector<float>{1, 1}));
  EXPECT_EQ(Keys(ControlScheme::kLander, {.left = true, .right = true}),
            (std::vector<float>{-1, 0}));
}

TEST(Controls, QuadrotorKeys) {
  EXPECT_EQ(Keys(ControlScheme::kQuadrotor, {}), (std::vector<float>{0, 0, 0, 0})) << "hover";
  EXPECT_EQ(Keys(ControlScheme::kQuadrotor, {.left = true}), (std::vector<float>{1, 0, 0, 0}));
  EXPECT_EQ(Keys(ControlScheme::kQuadrotor, {.up = true}), (std::vector<float>{0, 1, 0, 0}));
  EXPECT_EQ(Keys(ControlScheme::kQuadrotor, {.s = true}), (std::vector<float>{0, 0, -1, 0}));
  EXPECT_EQ(Keys(ControlScheme::kQuadrotor, {.d = true}), (std::vector<float>{0, 0, 0, -1}));
}

TEST(Controls, LanderSticksMapRawSoTheEnginesOwnDeadBandsApply) {
  std::vector<float> a(2);
  GamepadAction(ControlScheme::kLander, {.left_x = -0.3, .left_y = 0.02}, a);
  EXPECT_FLOAT_EQ(a[0], 0.02f);
  EXPECT_FLOAT_EQ(a[1], -0.3f);
  GamepadAction(ControlScheme::kLander, {.left_x = 3, .left_y = -2}, a);
  EXPECT_EQ(a, (std::vector<float>{-1, 1})) << "clipped";
}

TEST(Controls, QuadrotorSticksAreModeTwoWithADeadZone) {
  std::vector<float> a(4);
  GamepadAction(ControlScheme::kQuadrotor,
                {.left_x = 0.05, .left_y = -0.07, .right_x = 0.02, .right_y = 0.08}, a);
  EXPECT_EQ(a, (std::vector<float>{0, 0, 0, 0})) << "resting sticks hover";
  GamepadAction(ControlScheme::kQuadrotor, {.left_x = 1, .left_y = 1, .right_x = 1, .right_y = 1},
                a);
  // Right stick right flies right (a0 = -1), up flies forward; left stick up climbs, right yaws
  // right.
  EXPECT_EQ(a, (std::vector<float>{-1, 1, 1, -1}));
  GamepadAction(ControlScheme::kQuadrotor, {.right_y = 0.54}, a);
  EXPECT_NEAR(a[1], 0.5, 1e-6) << "continuous past the dead zone";
}

TEST(Controls, SchemesByEnvironmentName) {
  EXPECT_EQ(ControlSchemeFor("lunar-lander-continuous").value(), ControlScheme::kLander);
  EXPECT_EQ(ControlSchemeFor("lunar-lander-continuous-sparse").value(), ControlScheme::kLander);
  EXPECT_EQ(ControlSchemeFor("quadrotor-landing").value(), ControlScheme::kQuadrotor);
  const auto none = ControlSchemeFor("pendulum");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(none.status().message().find("quadrotor-landing"), std::string::npos);
}

TEST(Controls, InterveneHelpNamesTheTakeAndGiveBackKeys) {
  EXPECT_NE(InterveneHelpLine(ControlScheme::kLander, false).find("Space take control / give back"),
            std::string::npos);
  EXPECT_NE(InterveneHelpLine(ControlScheme::kQuadrotor, true).find("A take control / give back"),
            std::string::npos);
}

}  // namespace
}  // namespace col::pilot
