// What a person's keys and sticks mean in each environment: the action they
// command and the episode commands (start, pause, restart, discard, quit,
// screenshot). Plain values and pure functions, without SDL, so the maps are
// unit-tested and documented in one place (docs/pilot.md). Safe for concurrent use.
//
// Keyboard
//   lander:     Up       main engine (full power; released: off)
//               Left     the engine that pushes the lander left  (a1 = -1)
//               Right    the engine that pushes the lander right (a1 = +1)
//   quadrotor:  W / S    climb / descend             (a2 = +1 / -1)
//               A / D    yaw left / right            (a3 = +1 / -1)
//               Up/Down  fly forward / back          (a1 = +1 / -1)
//               Left/Right  fly left / right         (a0 = +1 / -1)
//   both:       Space start, pause, resume, next episode; R restart the episode
//               (same seed); Backspace discard it; F12 screenshot; Esc or Q quit.
//   intervene:  Space takes control of the watched actor and gives it back (the
//               flying keys as above while held); F12 screenshot; Esc or Q leaves,
//               giving control back first. P, R and Backspace do nothing: a run's
//               episode is not the pilot's to pause, restart or discard.
// Game controller (SDL's standard layout; sticks as a mode-2 pilot holds them)
//   lander:     left stick up: main engine (0 to full), left stick sideways: side engines
//   quadrotor:  left stick: climb/descend (up/down) and yaw (sideways);
//               right stick: forward/back (up/down) and left/right (sideways)
//   both:       A start/pause/next, Start pause, Y restart, B discard, Back quit.
//   intervene:  A takes control and gives it back; Back leaves (control given back first).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "idl/base/status.h"

namespace col::pilot {

// Which environment family the controls fly.
enum class ControlScheme { kLander, kQuadrotor };

// The scheme for an environment (registry name); InvalidArgument names the
// environments col-pilot has controls for.
Result<ControlScheme> ControlSchemeFor(const std::string& env_name);

// Keys held down at this frame.
struct HeldKeys {
  bool up = false, down = false, left = false, right = false;
  bool w = false, a = false, s = false, d = false;
};

// A game controller's sticks at this frame, each axis in [-1, 1], up and right positive.
struct Sticks {
  double left_x = 0, left_y = 0, right_x = 0, right_y = 0;
};

// Episode commands, from a key or button press (not held state).
enum class Command { kStart, kPause, kRestart, kDiscard, kQuit, kScreenshot };

// One frame of input.
struct PilotControls {
  HeldKeys keys;
  Sticks sticks;
  bool controller = false;        // a game controller is connected
  std::vector<Command> commands;  // pressed since the last frame, in order
};

// Sticks rest near, not at, zero: a value within this of 0 counts as 0 (and the
// rest of the range is rescaled to stay continuous) for the quadrotor, whose
// every axis is a rate. The lander's engines have their own dead bands (main
// engine off at a0 <= 0, side engines off at |a1| <= 0.5), so its sticks map raw.
inline constexpr double kStickDeadZone = 0.08;

// The action the keys command (`action` has 2 values for the lander, 4 for the quadrotor).
void KeyboardAction(ControlScheme scheme, const HeldKeys& keys, std::span<float> action);
// The action the sticks command.
void GamepadAction(ControlScheme scheme, const Sticks& sticks, std::span<float> action);

// "Space start/pause, R restart, ..." for the window's help line.
std::string HelpLine(ControlScheme scheme, bool gamepad);
// The same for col-pilot intervene: "Space take/give back  Up main ...".
std::string InterveneHelpLine(ControlScheme scheme, bool gamepad);

}  // namespace col::pilot
