#include "envsim/quadrotor_expert.h"

#include <algorithm>
#include <cmath>

namespace col::envsim {
namespace {

class QuadrotorExpert final : public Expert {
 public:
  QuadrotorExpert(const QuadrotorConfig& env, const QuadrotorExpertConfig& config)
      : env_(env),
        config_(config),
        velocity_alpha_(std::exp(-env.dt / env.velocity_tau)),
        yaw_alpha_(std::exp(-env.dt / env.yaw_rate_tau)),
        yaw_rate_per_unit_(env.yaw_rate_deg * std::acos(-1.0) / 180.0) {}

  void Reset(uint64_t /*seed*/) override { has_prev_ = false; }

  void Act(std::span<const float> obs, std::span<float> action) override {
    COL_CHECK(obs.size() == static_cast<size_t>(kQuadrotorObsDim));
    COL_CHECK(action.size() == static_cast<size_t>(kQuadrotorActionDim));
    const double x = obs[kObsX], y = obs[kObsY], z = obs[kObsZ];
    const double yaw = obs[kObsYaw];
    const double vx = obs[kObsVx], vy = obs[kObsVy], vz = obs[kObsVz];
    const double yaw_rate = obs[kObsYawRate];
    const double cyaw = std::cos(yaw), syaw = std::sin(yaw);

    // Gust estimate: invert the velocity lag over the last step to find the
    // command the vehicle actually followed, minus the one this pilot sent.
    double gust[4] = {0, 0, 0, 0};
    if (has_prev_) {
      const double cx = (vx - velocity_alpha_ * prev_v_[0]) / (1.0 - velocity_alpha_);
      const double cy = (vy - velocity_alpha_ * prev_v_[1]) / (1.0 - velocity_alpha_);
      const double pc = std::cos(prev_yaw_), ps = std::sin(prev_yaw_);
      const double forward = (pc * cx + ps * cy) / env_.lateral_speed;
      const double left = (-ps * cx + pc * cy) / env_.lateral_speed;
      const double rate_cmd = (yaw_rate - yaw_alpha_ * prev_yaw_rate_) / (1.0 - yaw_alpha_);
      gust[0] = left - prev_action_[0];
      gust[1] = forward - prev_action_[1];
      gust[3] = rate_cmd / yaw_rate_per_unit_ - prev_action_[3];
      for (double& g : gust)
        g = std::clamp(g, -config_.max_gust_estimate, config_.max_gust_estimate);
    }

    // Pad offset (pad minus vehicle) in the yaw frame: from the camera when the
    // pad is in view, else from the observed position.
    double forward = -(cyaw * x + syaw * y);
    double left = -(-syaw * x + cyaw * y);
    if (config_.use_camera && obs[kObsPadRadius] > 0.0f) {
      double px = obs[kObsPadCx], py = obs[kObsPadCy];
      if (env_.normalized_camera) {
        px = (px + 1.0) * 0.5 * env_.camera.width;
        py = (py + 1.0) * 0.5 * env_.camera.height;
      }
      const auto attitude = PinholeCamera::Attitude::From(obs[kObsRoll], obs[kObsPitch], 0.0);
      double f = 0, l = 0;
      if (env_.camera.BackProject(px, py, attitude, z + env_.camera_height, &f, &l)) {
        forward = f;
        left = l;
      }
    }

    // Lateral: approach the pad at a speed proportional to the offset.
    double want_f = config_.position_gain * forward, want_l = config_.position_gain * left;
    const double want = std::hypot(want_f, want_l);
    if (want > config_.max_approach_speed) {
      want_f *= config_.max_approach_speed / want;
      want_l *= config_.max_approach_speed / want;
    }
    const double v_f = cyaw * vx + syaw * vy, v_l = -syaw * vx + cyaw * vy;
    const double cmd_f = want_f + config_.velocity_gain * (want_f - v_f);
    const double cmd_l = want_l + config_.velocity_gain * (want_l - v_l);

    // Vertical: descend when over the pad, faster when high.
    const double offset = std::hypot(forward, left);
    double want_vz = 0.0;
    if (offset < config_.descend_radius) {
      want_vz = -std::clamp(config_.min_descent_speed + config_.descent_speed_per_m * z,
                            config_.min_descent_speed, config_.max_descent_speed);
    } else if (z > 3.0) {
      want_vz = -config_.high_descent_speed;
    }
    const double setpoint_rate = env_.altitude_step / env_.dt;  // m/s per unit a2
    const double a2 = want_vz / setpoint_rate + config_.vertical_gain * (want_vz - vz);

    // Yaw: hold heading zero.
    const double want_rate = -config_.yaw_gain * yaw;
    const double rate_cmd = want_rate + (want_rate - yaw_rate);

    action[0] = Clip(cmd_l / env_.lateral_speed - gust[0]);
    action[1] = Clip(cmd_f / env_.lateral_speed - gust[1]);
    action[2] = Clip(a2);
    action[3] = Clip(rate_cmd / yaw_rate_per_unit_ - gust[3]);

    has_prev_ = true;
    prev_v_[0] = vx;
    prev_v_[1] = vy;
    prev_yaw_ = yaw;
    prev_yaw_rate_ = yaw_rate;
    for (int i = 0; i < 4; ++i) prev_action_[i] = action[i];
  }

 private:
  static float Clip(double a) { return static_cast<float>(std::clamp(a, -1.0, 1.0)); }

  const QuadrotorConfig env_;
  const QuadrotorExpertConfig config_;
  const double velocity_alpha_, yaw_alpha_, yaw_rate_per_unit_;
  bool has_prev_ = false;
  double prev_v_[2] = {0, 0};
  double prev_yaw_ = 0, prev_yaw_rate_ = 0;
  double prev_action_[4] = {0, 0, 0, 0};
};

}  // namespace

std::unique_ptr<Expert> MakeQuadrotorExpert(const QuadrotorConfig& env_config,
                                            const QuadrotorExpertConfig& config) {
  return std::make_unique<QuadrotorExpert>(env_config, config);
}

std::unique_ptr<Expert> MakeQuadrotorExpert() { return MakeQuadrotorExpert(QuadrotorConfig{}); }

}  // namespace col::envsim
