// The pinhole camera's projection and back-projection invert each other under
// tilt and yaw, and put the pad where the frame conventions say.
#include "envsim/quadrotor_camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace col::envsim {
namespace {

TEST(PinholeCamera, LevelProjection) {
  PinholeCamera cam;
  const auto level = PinholeCamera::Attitude::From(0, 0, 0);
  // Pad 2 m ahead (+x) and 1 m left (+y) of a camera 4 m up.
  const PinholeCamera::PadView v = cam.Project(2.0, 1.0, -4.0, level, 0.5);
  ASSERT_TRUE(v.seen);
  EXPECT_DOUBLE_EQ(v.cy, 120.0 - 160.0 * 2.0 / 4.0);  // ahead: image top
  EXPECT_DOUBLE_EQ(v.cx, 160.0 - 160.0 * 1.0 / 4.0);  // left: image left
  EXPECT_DOUBLE_EQ(v.radius, 160.0 * 0.5 / 4.0);
  // Behind the camera or outside the image: not seen.
  EXPECT_FALSE(cam.Project(0.0, 0.0, 1.0, level, 0.5).seen);
  EXPECT_FALSE(cam.Project(0.0, 5.0, -4.0, level, 0.5).seen);  // 200 px left of centre
  EXPECT_FALSE(cam.Project(3.1, 0.0, -4.0, level, 0.5).seen);
}

TEST(PinholeCamera, YawRotatesTheImage) {
  PinholeCamera cam;
  // Facing +y (yaw 90 deg), a pad at world +y is straight ahead: image top.
  const auto a = PinholeCamera::Attitude::From(0, 0, std::acos(-1.0) / 2);
  const PinholeCamera::PadView v = cam.Project(0.0, 2.0, -4.0, a, 0.5);
  ASSERT_TRUE(v.seen);
  EXPECT_NEAR(v.cx, 160.0, 1e-9);
  EXPECT_NEAR(v.cy, 40.0, 1e-9);
}

TEST(PinholeCamera, PitchingForwardMovesThePadUpTheImage) {
  PinholeCamera cam;
  // Positive pitch tilts thrust toward +x (nose down), so the camera axis points
  // down and back: a pad straight below appears ahead of it, up the image.
  const PinholeCamera::PadView v =
      cam.Project(0.0, 0.0, -4.0, PinholeCamera::Attitude::From(0, 0.2, 0), 0.5);
  ASSERT_TRUE(v.seen);
  EXPECT_NEAR(v.cy, 120.0 - 160.0 * std::tan(0.2), 1e-9);
  EXPECT_NEAR(v.cx, 160.0, 1e-9);
}

TEST(PinholeCamera, BackProjectInvertsProject) {
  PinholeCamera cam;
  for (double roll : {-0.3, 0.0, 0.25}) {
    for (double pitch : {-0.35, 0.0, 0.1}) {
      for (double yaw : {0.0, 1.0, -2.5}) {
        const double fx = 0.7, fy = -0.4, h = 3.0;  // pad offset in the yaw frame
        const double rx = std::cos(yaw) * fx - std::sin(yaw) * fy;
        const double ry = std::sin(yaw) * fx + std::cos(yaw) * fy;
        const auto a = PinholeCamera::Attitude::From(roll, pitch, yaw);
        const PinholeCamera::PadView v = cam.Project(rx, ry, -h, a, 0.5);
        ASSERT_TRUE(v.seen);
        double forward = 0, left = 0;
        ASSERT_TRUE(cam.BackProject(v.cx, v.cy, PinholeCamera::Attitude::From(roll, pitch, 0), h,
                                    &forward, &left));
        EXPECT_NEAR(forward, fx, 1e-9) << roll << " " << pitch << " " << yaw;
        EXPECT_NEAR(left, fy, 1e-9) << roll << " " << pitch << " " << yaw;
      }
    }
  }
}

}  // namespace
}  // namespace col::envsim
