#include "actors/pilot/controls.h"

#include <algorithm>
#include <cmath>

#include "envsim/lunar_lander.h"
#include "envsim/quadrotor.h"
#include "idl/base/status.h"

namespace col::pilot {
namespace {

float Axis(bool positive, bool negative) {
  return (positive ? 1.0f : 0.0f) - (negative ? 1.0f : 0.0f);
}

float DeadZone(double v) {
  v = std::clamp(v, -1.0, 1.0);
  if (std::fabs(v) <= kStickDeadZone) return 0.0f;
  const double sign = v > 0 ? 1.0 : -1.0;
  return static_cast<float>(sign * (std::fabs(v) - kStickDeadZone) / (1.0 - kStickDeadZone));
}

}  // namespace

Result<ControlScheme> ControlSchemeFor(const std::string& env_name) {
  if (env_name == envsim::kLunarLanderName || env_name == envsim::kLunarLanderSparseName) {
    return ControlScheme::kLander;
  }
  if (env_name == envsim::kQuadrotorLandingName) return ControlScheme::kQuadrotor;
  return InvalidArgument(env_name + ": col-pilot has controls only for " +
                         envsim::kLunarLanderName + ", " + envsim::kLunarLanderSparseName +
                         " and " + envsim::kQuadrotorLandingName);
}

void KeyboardAction(ControlScheme scheme, const HeldKeys& k, std::span<float> action) {
  if (scheme == ControlScheme::kLander) {
    COL_CHECK(action.size() == 2);
    action[0] = k.up ? 1.0f : -1.0f;
    action[1] = Axis(k.right, k.left);
    return;
  }
  COL_CHECK(action.size() == 4);
  action[0] = Axis(k.left, k.right);  // a0 commands the speed to the left
  action[1] = Axis(k.up, k.down);     // a1 forward
  action[2] = Axis(k.w, k.s);         // a2 the altitude set-point
  action[3] = Axis(k.a, k.d);         // a3 the yaw rate, counter-clockwise positive
}

void GamepadAction(ControlScheme scheme, const Sticks& s, std::span<float> action) {
  if (scheme == ControlScheme::kLander) {
    COL_CHECK(action.size() == 2);
    action[0] = static_cast<float>(std::clamp(s.left_y, -1.0, 1.0));
    action[1] = static_cast<float>(std::clamp(s.left_x, -1.0, 1.0));
    return;
  }
  COL_CHECK(action.size() == 4);
  action[0] = -DeadZone(s.right_x);
  action[1] = DeadZone(s.right_y);
  action[2] = DeadZone(s.left_y);
  action[3] = -DeadZone(s.left_x);
}

std::string HelpLine(ControlScheme scheme, bool gamepad) {
  if (gamepad) {
    return scheme == ControlScheme::kLander
               ? "left stick: engines | A start/pause  Y restart  B discard  Back quit"
               : "left stick: climb, yaw | right stick: fly | A start/pause  Y restart  B discard";
  }
  return scheme == ControlScheme::kLander
             ? "Up main  Left/Right side | Space start/pause  R restart  Bksp discard  Esc quit"
             : "W/S climb  A/D yaw  arrows fly | Space start/pause  R restart  Bksp discard  Esc "
               "quit";
}

std::string InterveneHelpLine(ControlScheme scheme, bool gamepad) {
  if (gamepad) {
    return scheme == ControlScheme::kLander
               ? "A take control / give back | left stick: engines | Back leave"
               : "A take control / give back | left stick: climb, yaw | right stick: fly | Back "
                 "leave";
  }
  return scheme == ControlScheme::kLander
             ? "Space take control / give back | Up main  Left/Right side | F12 screenshot  Esc "
               "leave"
             : "Space take control / give back | W/S climb  A/D yaw  arrows fly | F12 screenshot "
               " Esc leave";
}

}  // namespace col::pilot
