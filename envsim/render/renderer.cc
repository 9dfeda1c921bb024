// The renderer registry and the heads-up line.
#include "envsim/render/renderer.h"

#include <cstdio>

#include "envsim/lunar_lander.h"
#include "envsim/quadrotor.h"
#include "envsim/render/lunar_lander_renderer.h"
#include "envsim/render/quadrotor_renderer.h"

namespace col::envsim {

Result<std::unique_ptr<Renderer>> MakeRenderer(const std::string& env_name) {
  if (env_name == kLunarLanderName || env_name == kLunarLanderSparseName ||
      env_name == kLunarLanderGymId) {
    return std::unique_ptr<Renderer>(std::make_unique<LunarLanderRenderer>());
  }
  if (env_name == kQuadrotorLandingName) {
    return std::unique_ptr<Renderer>(std::make_unique<QuadrotorRenderer>());
  }
  return NotFound("no renderer for environment '" + env_name + "' (known: " + kLunarLanderName +
                  ", " + kLunarLanderSparseName + ", " + kQuadrotorLandingName + ")");
}

std::string HeadsUpText(const HeadsUp& hud) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "step %lld  return %.2f  action ",
                static_cast<long long>(hud.step), hud.episode_return);
  std::string text = buf;
  if (hud.action.empty()) {
    text += "-";
  } else {
    text += "[";
    for (size_t i = 0; i < hud.action.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%s%+.2f", i ? " " : "", hud.action[i]);
      text += buf;
    }
    text += "]";
  }
  if (!hud.note.empty()) text += "  " + hud.note;
  return text;
}

}  // namespace col::envsim
