#include "actors/noise/ornstein_uhlenbeck.h"

#include <cmath>

#include "idl/base/status.h"

namespace col::actors {

OrnsteinUhlenbeckNoise::OrnsteinUhlenbeckNoise(const OrnsteinUhlenbeckConfig& config,
                                               int action_dim)
    : config_(config), state_(static_cast<size_t>(action_dim), config.initial), rng_(config.seed) {
  COL_CHECK(action_dim > 0);
  COL_CHECK(config.theta * config.dt > 0.0f && config.theta * config.dt <= 1.0f);
}

void OrnsteinUhlenbeckNoise::Reset() {
  for (float& x : state_) x = config_.initial;
}

void OrnsteinUhlenbeckNoise::Sample(std::span<float> out) {
  COL_CHECK(out.size() == state_.size());
  const float diffusion = config_.sigma * std::sqrt(config_.dt);
  for (size_t i = 0; i < state_.size(); ++i) {
    state_[i] += config_.theta * (config_.mu - state_[i]) * config_.dt + diffusion * normal_(rng_);
    out[i] = state_[i];
  }
}

double OrnsteinUhlenbeckNoise::StationaryStddev() const {
  const double decay = 1.0 - static_cast<double>(config_.theta) * config_.dt;
  return config_.sigma * std::sqrt(config_.dt / (1.0 - decay * decay));
}

}  // namespace col::actors
