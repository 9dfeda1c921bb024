// WindowInput: a person flying a watched actor from col-pilot's window
// (`col-pilot intervene --input keyboard|gamepad`). The window shows the
// actor's episode live, drawn by envsim/render from a LiveReplica (the
// pilot's own copy of the environment, stepped in lockstep with the stream),
// with the heads-up line saying who drives. Space (A on a controller) takes
// control and gives it back; while held, the keys or sticks map to actions
// through controls.h's maps, as in col-pilot record; F12 saves a screenshot;
// Esc, Q, Back or closing the window leaves (control given back first).
// Not thread-safe: one owner, the thread that created it (SDL's event thread).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "actors/pilot/controls.h"
#include "actors/pilot/input.h"
#include "actors/pilot/live_replica.h"
#include "actors/pilot/window.h"
#include "envsim/render/renderer.h"
#include "idl/base/status.h"
#include "idl/core/environment_spec.h"

namespace col::pilot {

struct WindowInputConfig {
  std::string device = "keyboard";   // keyboard | gamepad: what flies while control is held
  std::string screenshot_dir = ".";  // where F12 writes col-pilot-<n>.png
};

class WindowInput : public PilotInput {
 public:
  // Opens the window col-pilot intervene flies `actor` ("col-actor/0") from,
  // before the environment is known (at the size of the lander's picture):
  // InvalidArgument naming the fix when there is no display.
  static Result<std::unique_ptr<PilotWindow>> OpenWindow(const std::string& actor);
  // Flies `actor` acting in `env` from `window` (OpenWindow's), resized to the
  // environment's picture. InvalidArgument for an environment col-pilot has no
  // controls or picture for.
  static Result<std::unique_ptr<WindowInput>> Create(const EnvSpec& env, const std::string& actor,
                                                     const WindowInputConfig& config,
                                                     std::unique_ptr<PilotWindow> window);

  void Observe(const ActorLive& live) override;
  PilotIntent Frame(const PilotView& view, std::span<float> action) override;
  std::string device() const override;
  bool interactive() const override { return true; }

 private:
  WindowInput(const WindowInputConfig& config, const std::string& actor, EnvironmentSpec spec,
              ControlScheme scheme, std::unique_ptr<LiveReplica> replica,
              std::unique_ptr<envsim::Renderer> renderer, std::unique_ptr<PilotWindow> window);
  Status Draw(const PilotView& view);
  Status Screenshot();

  const WindowInputConfig config_;
  const std::string actor_;
  const EnvironmentSpec spec_;
  const ControlScheme scheme_;
  std::unique_ptr<LiveReplica> replica_;
  std::unique_ptr<envsim::Renderer> renderer_;
  std::unique_ptr<PilotWindow> window_;
  envsim::Image frame_;
  envsim::HeadsUp hud_;
  Controller drawn_by_ = CONTROLLER_UNSPECIFIED;  // who drove the step drawn
  std::string title_;
  std::string note_;            // a message for the person (nothing to fly by yet, refused)
  bool announced_ = false;      // "the window shows ..." said
  bool told_diverged_ = false;  // divergence said (once per run)
  int diverged_episodes_ = 0;
  int screenshots_ = 0;
  std::string device_seen_;  // the controller flown with
};

}  // namespace col::pilot
