// QuadrotorRenderer: draws the quadrotor landing task in one 800 x 500 frame:
// a top-down view (left, 480 x 480, 60 px/m, world x right and y up) with the pad,
// the vehicle at its yaw and the wind gust as an arrow; a side view (top right,
// 320 x 240, world x and altitude z) with the tilt, the altitude set-point and
// the ceiling (the vehicle drawn 2.5 times its size); the simulated downward camera's 320 x 240
// image (bottom right) with the pad as the camera sees it and the detection the agent observes; and
// the heads-up line along the bottom. Not thread-safe: one owner.
#pragma once

#include <memory>

#include "envsim/render/renderer.h"

namespace col::envsim {

namespace render_internal {
class CairoCanvas;
}

// The layout, pixels (tests locate the views with these).
inline constexpr int kQuadrotorFrameWidth = 800;
inline constexpr int kQuadrotorFrameHeight = 500;
inline constexpr int kQuadrotorTopViewSize = 480;          // the top-down view's square, at (0, 0)
inline constexpr double kQuadrotorTopPixelsPerMetre = 60;  // its scale; world (0, 0) at its centre
inline constexpr int kQuadrotorSideX = 480, kQuadrotorSideY = 0;  // side view's corner
inline constexpr int kQuadrotorSideWidth = 320, kQuadrotorSideHeight = 240;
inline constexpr double kQuadrotorSidePixelsPerMetre = 18;  // world x = 0 at the side view's centre
inline constexpr int kQuadrotorSideGroundY = 225;           // z = 0, from the side view's top
inline constexpr int kQuadrotorCameraX = 480, kQuadrotorCameraY = 240;  // camera image's corner

class QuadrotorRenderer final : public Renderer {
 public:
  QuadrotorRenderer();
  ~QuadrotorRenderer() override;

  int width() const override { return kQuadrotorFrameWidth; }
  int height() const override { return kQuadrotorFrameHeight; }
  double frames_per_second() const override { return 10.0; }
  // InvalidArgument unless env is a QuadrotorLanding. A camera of another size is
  // scaled into the 320 x 240 view.
  Status Render(const Environment& env, const HeadsUp& hud, Image* image) override;

 private:
  std::unique_ptr<render_internal::CairoCanvas> canvas_;
};

}  // namespace col::envsim
