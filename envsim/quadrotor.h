// The gusty quadrotor landing task (registry name "quadrotor-landing"): a
// self-contained stand-in for the paper's AirSim task. A small quadrotor starts
// 6 m above a landing pad and must touch down on it under wind gusts; it sees
// its own state and the pad in a downward camera. The model, its parameters and
// the end conditions are documented in docs/envsim_quadrotor.md.
// A QuadrotorLanding is not thread-safe: one owner. It holds no global state.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "envsim/environment.h"
#include "envsim/quadrotor_camera.h"

namespace col::envsim {

inline constexpr char kQuadrotorLandingName[] = "quadrotor-landing";
inline constexpr int kQuadrotorObsDim = 15;
inline constexpr int kQuadrotorActionDim = 4;

// Observation layout (index of each field in the 15-vector).
enum QuadrotorObs : int {
  kObsX = 0,      // position x, m
  kObsY,          // position y, m
  kObsZ,          // position z = height of the skids above the pad, m
  kObsPitch,      // rad
  kObsRoll,       // rad
  kObsYaw,        // rad, wrapped to (-pi, pi]
  kObsVx,         // linear velocity, world frame, m/s
  kObsVy,         // m/s
  kObsVz,         // m/s
  kObsRollRate,   // angular velocity about x, rad/s
  kObsPitchRate,  // angular velocity about y, rad/s
  kObsYawRate,    // angular velocity about z, rad/s
  kObsPadCx,      // pad centre in the camera image, pixels from the left (0 when not seen)
  kObsPadCy,      // pixels from the top (0 when not seen)
  kObsPadRadius,  // pad radius in the image, pixels (0 when not seen)
};

// Every parameter of the task. Defaults describe a small (~1 kg, 0.5 m) quadrotor
// and the paper's task; docs/envsim_quadrotor.md explains each choice.
struct QuadrotorConfig {
  // Control interface (the paper's action scaling).
  double dt = 0.1;             // control period, s (10 Hz)
  double lateral_speed = 2.5;  // commanded lateral speed per unit action (a0 -> vy, a1 -> vx), m/s
  double altitude_step = 0.2;  // altitude set-point change per unit action a2 per step, m
  double yaw_rate_deg = 25.0;  // commanded yaw rate per unit action a3, deg/s

  // Vehicle response.
  double velocity_tau = 0.35;       // time constant of the velocity-tracking lag, s
  double attitude_tau = 0.12;       // time constant of pitch/roll following the commanded tilt, s
  double yaw_rate_tau = 0.10;       // time constant of the yaw-rate lag, s
  double altitude_gain = 1.5;       // vertical speed command per metre of set-point error, 1/s
  double max_vertical_speed = 2.0;  // limit of the vertical speed command, m/s
  double setpoint_window = 1.5;     // the altitude set-point is kept within this of the height, m
  double max_tilt_deg = 35.0;       // limit of commanded pitch and roll, deg
  double gravity = 9.81;            // m/s^2 (tilt = commanded acceleration / g)

  // Episode start and limits.
  double start_height = 6.0;    // initial height above the pad, m
  double start_x_range = 1.0;   // initial x ~ U(-range, range), m
  double start_y_range = 2.0;   // initial y ~ U(-range, range), m
  int max_episode_steps = 500;  // the step that reaches this is truncated (END_TIME_LIMIT)
  double ceiling = 12.0;        // height above which the episode ends (END_OUT_OF_BOUNDS), m
  double unstable_yaw_rate_deg = 35.0;  // |yaw rate| above this ends it (END_UNSTABLE), deg/s

  // Touchdown (height reaches 0): a landing when all three hold, else a crash.
  double landing_max_vertical_speed = 1.0;    // m/s
  double landing_max_horizontal_speed = 1.0;  // m/s
  double landing_max_tilt_deg = 20.0;         // max |pitch| and |roll|, deg

  // Wind gusts, added to the clipped normalised action.
  double gust_start_probability = 0.65;  // per step, when no gust is active
  int gust_min_steps = 5;                // shortest gust, steps
  int gust_max_steps = 15;               // longest gust, steps
  double gust_amplitude = 0.25;          // gust = amplitude (1 - cos(pi k / N)) per axis direction
  bool gust_on_yaw = true;               // also gust the yaw-rate axis a3 (else only a0..a2)

  // Landing pad and camera.
  double pad_radius = 0.75;        // m; a touchdown at the rim scores 1 / (1 + 0.75^2) = 0.64
  double camera_height = 0.10;     // camera above the skids (the position reference), m
  PinholeCamera camera;            // 320 x 240 pixels, 90 deg horizontal field of view
  bool normalized_camera = false;  // true: cx, cy in [-1, 1] about the image centre and
                                   // radius / (width / 2), instead of pixels (0, 0, 0 unseen)
};

// InvalidArgument naming the first field out of its range (non-positive time
// constants or limits, gust_min_steps > gust_max_steps, a probability outside
// [0, 1], ...). Tools that build a config from flags call this first.
Status ValidateQuadrotorConfig(const QuadrotorConfig& config);

// The wind gust acting on the current step (exposed for tests and tools).
struct QuadrotorGust {
  bool active = false;             // a gust acted on this step
  int step = 0;                    // k: 1 on a gust's first step ... length on its last
  int length = 0;                  // N, steps
  std::array<int, 4> direction{};  // per action axis, in {-1, 0, 1}
  std::array<double, 4> value{};   // added to the normalised action this step
  int64_t started = 0;             // gusts started since Reset
};

// The vehicle's state after the latest Reset or Step (what the observation
// holds, in double), for renderers and tools.
struct QuadrotorState {
  double pos[3] = {0, 0, 0};            // x, y and the skids' height z above the pad, m
  double vel[3] = {0, 0, 0};            // world frame, m/s
  double roll = 0, pitch = 0, yaw = 0;  // rad
  double roll_rate = 0, pitch_rate = 0, yaw_rate = 0;  // rad/s
  int steps = 0;                                       // steps since Reset
};

class QuadrotorLanding final : public Environment {
 public:
  // REQUIRES: ValidateQuadrotorConfig(config).ok() (checked).
  explicit QuadrotorLanding(const QuadrotorConfig& config = {});

  const EnvironmentSpec& spec() const override { return spec_; }
  void Reset(uint64_t seed, std::span<float> obs) override;
  StepResult Step(std::span<const float> action, std::span<float> obs) override;

  const QuadrotorConfig& config() const { return config_; }
  // The gust applied by the last Step (inactive after Reset).
  const QuadrotorGust& gust() const { return gust_; }
  // Current altitude set-point, m (not observed by the agent).
  double altitude_setpoint() const { return z_sp_; }
  QuadrotorState state() const;

 private:
  double Uniform();  // [0, 1)
  void WriteObs(std::span<float> obs) const;

  const QuadrotorConfig config_;
  EnvironmentSpec spec_;
  // Exact discretisation of the first-order lags over one control period.
  double velocity_alpha_, velocity_beta_;  // v' = c + (v - c) alpha; p' = p + c dt + (v - c) beta
  double attitude_alpha_;
  double yaw_alpha_, yaw_beta_;
  double max_tilt_, landing_tilt_, unstable_yaw_rate_, yaw_rate_per_unit_;

  uint64_t rng_ = 0;  // splitmix64 state
  bool running_ = false;
  int steps_ = 0;
  double pos_[3] = {0, 0, 0};
  double vel_[3] = {0, 0, 0};
  double roll_ = 0, pitch_ = 0, yaw_ = 0;
  double roll_rate_ = 0, pitch_rate_ = 0, yaw_rate_ = 0;
  double z_sp_ = 0;
  QuadrotorGust gust_;
};

// REQUIRES: ValidateQuadrotorConfig(config).ok() (checked).
std::unique_ptr<Environment> MakeQuadrotorLanding(const QuadrotorConfig& config = {});

}  // namespace col::envsim
