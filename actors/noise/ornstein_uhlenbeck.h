// Ornstein-Uhlenbeck action noise, the DDPG baseline's temporally correlated
// exploration: x += theta (mu - x) dt + sigma sqrt(dt) N(0, 1), per dimension,
// reset to `initial` at each episode (OpenAI baselines' form, x0). Not
// thread-safe: one owner.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "actors/noise/interface.h"

namespace col::actors {

struct OrnsteinUhlenbeckConfig {
  float theta = 0.15f;   // mean-reversion rate
  float sigma = 0.2f;    // diffusion scale
  float mu = 0.0f;       // long-run mean
  float dt = 1e-2f;      // time step (baselines' default)
  float initial = 0.0f;  // state at construction and after Reset
  uint64_t seed = 0;     // RNG seed
};

class OrnsteinUhlenbeckNoise final : public ActionNoise {
 public:
  // REQUIRES: action_dim > 0, theta * dt in (0, 1].
  OrnsteinUhlenbeckNoise(const OrnsteinUhlenbeckConfig& config, int action_dim);

  void Reset() override;
  // REQUIRES: out.size() == action_dim.
  void Sample(std::span<float> out) override;

  // Stationary standard deviation: sigma sqrt(dt / (1 - (1 - theta dt)^2)).
  double StationaryStddev() const;

 private:
  OrnsteinUhlenbeckConfig config_;
  std::vector<float> state_;
  std::mt19937_64 rng_;
  std::normal_distribution<float> normal_;
};

}  // namespace col::actors
