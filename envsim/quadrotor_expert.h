// A scripted pilot for quadrotor-landing: it locates the pad from the camera
// features (falling back to the observed position when the pad is out of view),
// estimates the gust from how the velocity answered its last command, and flies
// a descending approach that slows near the ground. The control law is in
// docs/envsim_quadrotor.md. Not thread-safe: one owner, one environment.
#pragma once

#include <memory>

#include "envsim/expert.h"
#include "envsim/quadrotor.h"

namespace col::envsim {

// Gains and limits of the scripted pilot.
struct QuadrotorExpertConfig {
  double position_gain = 1.0;         // desired lateral speed per metre of pad offset, 1/s
  double max_approach_speed = 1.5;    // limit of the desired lateral speed, m/s
  double velocity_gain = 1.0;         // extra command per m/s of lateral speed error
  double descend_radius = 0.8;        // descend only while the pad is this close laterally, m
  double min_descent_speed = 0.35;    // descent speed at touchdown, m/s
  double descent_speed_per_m = 0.25;  // extra descent speed per metre of height, m/s per m
  double max_descent_speed = 1.2;     // m/s
  double high_descent_speed = 0.3;    // descent while off the pad but above 3 m, m/s
  double vertical_gain = 1.0;         // extra a2 per m/s of vertical speed error
  double yaw_gain = 1.0;              // desired yaw rate per radian of yaw, 1/s
  double max_gust_estimate = 0.6;     // bound on the estimated gust per axis (normalised)
  bool use_camera = true;             // false: steer from the observed position only
};

// The pilot for an environment built with `env_config` (it uses the camera
// intrinsics, action scaling and time constants from it).
std::unique_ptr<Expert> MakeQuadrotorExpert(const QuadrotorConfig& env_config,
                                            const QuadrotorExpertConfig& config = {});
// The pilot for the default QuadrotorConfig.
std::unique_ptr<Expert> MakeQuadrotorExpert();

}  // namespace col::envsim
