#include "envsim/quadrotor.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

namespace col::envsim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Plausibility bounds (EnvironmentSpec), measured by tests/envsim/plausibility_test.cc:
// max |obs| 320 (random) / 1520 (heuristic: the pad seen up close, in pixels);
// the reward is 1 / (1 + d^2) <= 1.
constexpr float kObsAbsMax = 1e5f;
constexpr float kRewardAbsMax = 100.0f;

double WrapAngle(double a) {
  if (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

Status ValidateQuadrotorConfig(const QuadrotorConfig& c) {
  const std::pair<const char*, double> positive[] = {
      {"dt", c.dt},
      {"lateral_speed", c.lateral_speed},
      {"altitude_step", c.altitude_step},
      {"yaw_rate_deg", c.yaw_rate_deg},
      {"velocity_tau", c.velocity_tau},
      {"attitude_tau", c.attitude_tau},
      {"yaw_rate_tau", c.yaw_rate_tau},
      {"altitude_gain", c.altitude_gain},
      {"max_vertical_speed", c.max_vertical_speed},
      {"setpoint_window", c.setpoint_window},
      {"max_tilt_deg", c.max_tilt_deg},
      {"gravity", c.gravity},
      {"start_height", c.start_height},
      {"ceiling", c.ceiling},
      {"unstable_yaw_rate_deg", c.unstable_yaw_rate_deg},
      {"landing_max_vertical_speed", c.landing_max_vertical_speed},
      {"landing_max_horizontal_speed", c.landing_max_horizontal_speed},
      {"landing_max_tilt_deg", c.landing_max_tilt_deg},
      {"pad_radius", c.pad_radius},
      {"camera_height", c.camera_height},
      {"camera.focal_px", c.camera.focal_px},
  };
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return InvalidArgument(std::string("quadrotor config: ") + name + " is " +
                             std::to_string(value) + ", must be finite and > 0");
    }
  }
  if (!(c.start_x_range >= 0.0) || !(c.start_y_range >= 0.0) || !std::isfinite(c.start_x_range) ||
      !std::isfinite(c.start_y_range)) {
    return InvalidArgument("quadrotor config: start_x_range/start_y_range must be finite and >= 0");
  }
  if (c.start_height >= c.ceiling) {
    return InvalidArgument("quadrotor config: start_height " + std::to_string(c.start_height) +
                           " is not below ceiling " + std::to_string(c.ceiling));
  }
  if (c.max_episode_steps < 1) {
    return InvalidArgument("quadrotor config: max_episode_steps " +
                           std::to_string(c.max_episode_steps) + " must be >= 1");
  }
  if (!(c.gust_start_probability >= 0.0 && c.gust_start_probability <= 1.0)) {
    return InvalidArgument("quadrotor config: gust_start_probability " +
                           std::to_string(c.gust_start_probability) + " is outside [0, 1]");
  }
  if (c.gust_min_steps < 1 || c.gust_max_steps < c.gust_min_steps) {
    return InvalidArgument("quadrotor config: gust steps " + std::to_string(c.gust_min_steps) +
                           ".." + std::to_string(c.gust_max_steps) +
                           " must satisfy 1 <= gust_min_steps <= gust_max_steps");
  }
  if (!(c.gust_amplitude >= 0.0) || !std::isfinite(c.gust_amplitude)) {
    return InvalidArgument("quadrotor config: gust_amplitude must be finite and >= 0");
  }
  if (c.camera.width < 1 || c.camera.height < 1) {
    return InvalidArgument("quadrotor config: camera is " + std::to_string(c.camera.width) + "x" +
                           std::to_string(c.camera.height) + " pixels, must be at least 1x1");
  }
  return Status::Ok();
}

QuadrotorLanding::QuadrotorLanding(const QuadrotorConfig& config) : config_(config) {
  const Status valid = ValidateQuadrotorConfig(config_);
  COL_CHECK_MSG(valid.ok(), valid.message().c_str());
  spec_.name = kQuadrotorLandingName;
  spec_.obs_dim = kQuadrotorObsDim;
  spec_.action_dim = kQuadrotorActionDim;
  spec_.action_low.assign(kQuadrotorActionDim, -1.0f);
  spec_.action_high.assign(kQuadrotorActionDim, 1.0f);
  spec_.max_episode_steps = config_.max_episode_steps;
  spec_.steps_per_second = 1.0 / config_.dt;
  spec_.obs_abs_max = kObsAbsMax;
  spec_.reward_abs_max = kRewardAbsMax;

  velocity_alpha_ = std::exp(-config_.dt / config_.velocity_tau);
  velocity_beta_ = config_.velocity_tau * (1.0 - velocity_alpha_);
  attitude_alpha_ = std::exp(-config_.dt / config_.attitude_tau);
  yaw_alpha_ = std::exp(-config_.dt / config_.yaw_rate_tau);
  yaw_beta_ = config_.yaw_rate_tau * (1.0 - yaw_alpha_);
  max_tilt_ = config_.max_tilt_deg * kDegToRad;
  landing_tilt_ = config_.landing_max_tilt_deg * kDegToRad;
  unstable_yaw_rate_ = config_.unstable_yaw_rate_deg * kDegToRad;
  yaw_rate_per_unit_ = config_.yaw_rate_deg * kDegToRad;
}

double QuadrotorLanding::Uniform() {
  return static_cast<double>(SplitMix64(rng_) >> 11) * 0x1.0p-53;
}

void QuadrotorLanding::Reset(uint64_t seed, std::span<float> obs) {
  COL_CHECK(obs.size() == static_cast<size_t>(kQuadrotorObsDim));
  rng_ = seed ^ 0x51a7e0c0ffee1234ULL;
  SplitMix64(rng_);
  pos_[0] = config_.start_x_range * (2.0 * Uniform() - 1.0);
  pos_[1] = config_.start_y_range * (2.0 * Uniform() - 1.0);
  pos_[2] = config_.start_height;
  vel_[0] = vel_[1] = vel_[2] = 0.0;
  roll_ = pitch_ = yaw_ = 0.0;
  roll_rate_ = pitch_rate_ = yaw_rate_ = 0.0;
  z_sp_ = pos_[2];
  gust_ = QuadrotorGust{};
  steps_ = 0;
  running_ = true;
  WriteObs(obs);
}

StepResult QuadrotorLanding::Step(std::span<const float> action, std::span<float> obs) {
  COL_CHECK(running_);
  COL_CHECK(action.size() == static_cast<size_t>(kQuadrotorActionDim));
  COL_CHECK(obs.size() == static_cast<size_t>(kQuadrotorObsDim));
  const QuadrotorConfig& c = config_;

  // Wind: a gust starts with some probability when none is active, then follows
  // amplitude (1 - cos(pi k / N)), k = 1..N, along its per-axis direction.
  if (gust_.active && gust_.step >= gust_.length) gust_.active = false;
  if (!gust_.active && Uniform() < c.gust_start_probability) {
    gust_.active = true;
    gust_.step = 0;
    const int span = c.gust_max_steps - c.gust_min_steps + 1;
    gust_.length = c.gust_min_steps + static_cast<int>(Uniform() * span);
    const int axes = c.gust_on_yaw ? 4 : 3;
    for (int i = 0; i < 4; ++i) {
      gust_.direction[i] = i < axes ? static_cast<int>(Uniform() * 3.0) - 1 : 0;
    }
    ++gust_.started;
  }
  if (gust_.active) {
    ++gust_.step;
    const double m =
        c.gust_amplitude * (1.0 - std::cos(std::numbers::pi * gust_.step / gust_.length));
    for (int i = 0; i < 4; ++i) gust_.value[i] = m * gust_.direction[i];
  } else {
    gust_.value = {0.0, 0.0, 0.0, 0.0};
  }

  double u[4];
  for (int i = 0; i < 4; ++i) {
    const double a =
        std::isnan(action[i]) ? 0.0 : std::clamp(static_cast<double>(action[i]), -1.0, 1.0);
    u[i] = a + gust_.value[i];
  }

  // Velocity commands in the yaw frame (a1 forward, a0 left) to the world frame.
  const double cyaw = std::cos(yaw_), syaw = std::sin(yaw_);
  const double vxb = c.lateral_speed * u[1], vyb = c.lateral_speed * u[0];
  double cmd[3];
  cmd[0] = cyaw * vxb - syaw * vyb;
  cmd[1] = syaw * vxb + cyaw * vyb;
  z_sp_ = std::clamp(z_sp_ + c.altitude_step * u[2], pos_[2] - c.setpoint_window,
                     pos_[2] + c.setpoint_window);
  cmd[2] =
      std::clamp(c.altitude_gain * (z_sp_ - pos_[2]), -c.max_vertical_speed, c.max_vertical_speed);

  // Attitude follows the tilt that the commanded acceleration needs (small angle).
  const double ax = (cmd[0] - vel_[0]) / c.velocity_tau;
  const double ay = (cmd[1] - vel_[1]) / c.velocity_tau;
  const double axb = cyaw * ax + syaw * ay, ayb = -syaw * ax + cyaw * ay;
  const double pitch_cmd = std::clamp(axb / c.gravity, -max_tilt_, max_tilt_);
  const double roll_cmd = std::clamp(-ayb / c.gravity, -max_tilt_, max_tilt_);
  const double pitch = pitch_cmd + (pitch_ - pitch_cmd) * attitude_alpha_;
  const double roll = roll_cmd + (roll_ - roll_cmd) * attitude_alpha_;
  pitch_rate_ = (pitch - pitch_) / c.dt;
  roll_rate_ = (roll - roll_) / c.dt;
  pitch_ = pitch;
  roll_ = roll;

  const double yaw_rate_cmd = yaw_rate_per_unit_ * u[3];
  yaw_ = WrapAngle(yaw_ + yaw_rate_cmd * c.dt + (yaw_rate_ - yaw_rate_cmd) * yaw_beta_);
  yaw_rate_ = yaw_rate_cmd + (yaw_rate_ - yaw_rate_cmd) * yaw_alpha_;

  for (int i = 0; i < 3; ++i) {
    pos_[i] += cmd[i] * c.dt + (vel_[i] - cmd[i]) * velocity_beta_;
    vel_[i] = cmd[i] + (vel_[i] - cmd[i]) * velocity_alpha_;
  }
  ++steps_;

  StepResult r;
  if (pos_[2] <= 0.0) {
    pos_[2] = 0.0;
    const bool gentle = std::abs(vel_[2]) <= c.landing_max_vertical_speed &&
                        std::hypot(vel_[0], vel_[1]) <= c.landing_max_horizontal_speed &&
                        std::abs(pitch_) <= landing_tilt_ && std::abs(roll_) <= landing_tilt_;
    r.terminated = true;
    r.end = gentle ? END_LANDED : END_CRASHED;
  } else if (pos_[2] > c.ceiling) {
    r.terminated = true;
    r.end = END_OUT_OF_BOUNDS;
  } else if (std::abs(yaw_rate_) > unstable_yaw_rate_) {
    r.terminated = true;
    r.end = END_UNSTABLE;
  } else if (steps_ >= c.max_episode_steps) {
    r.truncated = true;
    r.end = END_TIME_LIMIT;
  }
  if (r.terminated || r.truncated) {
    const double d2 = pos_[0] * pos_[0] + pos_[1] * pos_[1] + pos_[2] * pos_[2];
    r.reward = static_cast<float>(1.0 / (1.0 + d2));
    running_ = false;
  }
  WriteObs(obs);
  return r;
}

void QuadrotorLanding::WriteObs(std::span<float> obs) const {
  obs[kObsX] = static_cast<float>(pos_[0]);
  obs[kObsY] = static_cast<float>(pos_[1]);
  obs[kObsZ] = static_cast<float>(pos_[2]);
  obs[kObsPitch] = static_cast<float>(pitch_);
  obs[kObsRoll] = static_cast<float>(roll_);
  obs[kObsYaw] = static_cast<float>(yaw_);
  obs[kObsVx] = static_cast<float>(vel_[0]);
  obs[kObsVy] = static_cast<float>(vel_[1]);
  obs[kObsVz] = static_cast<float>(vel_[2]);
  obs[kObsRollRate] = static_cast<float>(roll_rate_);
  obs[kObsPitchRate] = static_cast<float>(pitch_rate_);
  obs[kObsYawRate] = static_cast<float>(yaw_rate_);

  const PinholeCamera& cam = config_.camera;
  const PinholeCamera::PadView view =
      cam.Project(-pos_[0], -pos_[1], -(pos_[2] + config_.camera_height),
                  PinholeCamera::Attitude::From(roll_, pitch_, yaw_), config_.pad_radius);
  if (!view.seen) {
    obs[kObsPadCx] = obs[kObsPadCy] = obs[kObsPadRadius] = 0.0f;
  } else if (config_.normalized_camera) {
    const double half_w = 0.5 * cam.width, half_h = 0.5 * cam.height;
    obs[kObsPadCx] = static_cast<float>((view.cx - half_w) / half_w);
    obs[kObsPadCy] = static_cast<float>((view.cy - half_h) / half_h);
    obs[kObsPadRadius] = static_cast<float>(view.radius / half_w);
  } else {
    obs[kObsPadCx] = static_cast<float>(view.cx);
    obs[kObsPadCy] = static_cast<float>(view.cy);
    obs[kObsPadRadius] = static_cast<float>(view.radius);
  }
}

QuadrotorState QuadrotorLanding::state() const {
  QuadrotorState s;
  for (int i = 0; i < 3; ++i) {
    s.pos[i] = pos_[i];
    s.vel[i] = vel_[i];
  }
  s.roll = roll_;
  s.pitch = pitch_;
  s.yaw = yaw_;
  s.roll_rate = roll_rate_;
  s.pitch_rate = pitch_rate_;
  s.yaw_rate = yaw_rate_;
  s.steps = steps_;
  return s;
}

std::unique_ptr<Environment> MakeQuadrotorLanding(const QuadrotorConfig& config) {
  return std::make_unique<QuadrotorLanding>(config);
}

}  // namespace col::envsim
