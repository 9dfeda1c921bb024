// Pictures of the environments: an RGB8 Image, the heads-up line drawn on each
// frame, and a Renderer per environment kind, made by environment name
// (MakeRenderer). Cairo stays inside envsim/render's .cc files: this header pulls
// in nothing but the standard library and the Environment interface.
// A Renderer is not thread-safe: one owner (it reuses one drawing surface).
// Images are plain values. MakeRenderer is safe for concurrent use.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "envsim/environment.h"
#include "idl/base/status.h"

namespace col::envsim {

// An 8-bit RGB picture, row-major, top row first, no padding.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3 bytes

  // The three bytes of pixel (x, y). REQUIRES: 0 <= x < width, 0 <= y < height.
  const uint8_t* at(int x, int y) const {
    return rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
  }
};

// What the heads-up line shows besides the picture of the state.
struct HeadsUp {
  int64_t step = 0;           // environment steps since Reset (0: the reset frame)
  double episode_return = 0;  // undiscounted return so far
  std::vector<float> action;  // the action the last step applied (empty on the reset frame)
  std::string note;           // appended to the line when not empty ("paused", "landed", ...)
};

class Renderer {
 public:
  virtual ~Renderer() = default;

  // Size of every frame, pixels.
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Frames per second of the environment's real time: one frame per control step
  // (the lander 50, the quadrotor 10).
  virtual double frames_per_second() const = 0;

  // Draws `env`'s current state (after Reset or a Step) and `hud` into *image,
  // resized to width() x height(). The lander's engine flames follow hud.action.
  // InvalidArgument when `env` is not the kind this renderer draws.
  virtual Status Render(const Environment& env, const HeadsUp& hud, Image* image) = 0;
};

// The renderer for a registered environment name ("lunar-lander-continuous",
// its sparse variant, "quadrotor-landing"). NotFound lists the names it knows.
Result<std::unique_ptr<Renderer>> MakeRenderer(const std::string& env_name);

// The heads-up line's text: "step 12  return -3.41  action [+0.50 -1.00]" and the note.
std::string HeadsUpText(const HeadsUp& hud);

}  // namespace col::envsim
