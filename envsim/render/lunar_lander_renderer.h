// LunarLanderRenderer: draws LunarLanderContinuous as gym 0.21 does, in its
// 600 x 400 viewport at 30 pixels per metre: white ground under the black sky
// polygons, the lander body and legs in purple with a dark outline, the pad's two
// flags, and engine flames whose size and colour follow the throttle of the
// action (gym's particles, which are cosmetic, drawn as flames). The heads-up
// line is written on the ground along the bottom. Not thread-safe: one owner.
#pragma once

#include <memory>

#include "envsim/render/renderer.h"

namespace col::envsim {

namespace render_internal {
class CairoCanvas;
}

// Gym's viewport and scale.
inline constexpr int kLanderViewportWidth = 600;
inline constexpr int kLanderViewportHeight = 400;
inline constexpr double kLanderPixelsPerMetre = 30.0;

class LunarLanderRenderer final : public Renderer {
 public:
  LunarLanderRenderer();
  ~LunarLanderRenderer() override;

  int width() const override { return kLanderViewportWidth; }
  int height() const override { return kLanderViewportHeight; }
  double frames_per_second() const override { return 50.0; }
  // REQUIRES: env was Reset at least once. InvalidArgument unless env is a LunarLander.
  Status Render(const Environment& env, const HeadsUp& hud, Image* image) override;

 private:
  std::unique_ptr<render_internal::CairoCanvas> canvas_;
};

}  // namespace col::envsim
