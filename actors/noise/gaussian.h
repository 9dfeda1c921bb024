// Independent Gaussian action noise N(0, sigma^2) per dimension and step (the
// authors' CoL code, sigma 0.25). Not thread-safe: one owner.
#pragma once

#include <cstdint>
#include <random>

#include "actors/noise/interface.h"

namespace col::actors {

struct GaussianNoiseConfig {
  float sigma = 0.25f;  // standard deviation per action dimension
  uint64_t seed = 0;    // RNG seed
};

class GaussianNoise final : public ActionNoise {
 public:
  explicit GaussianNoise(const GaussianNoiseConfig& config);

  void Reset() override {}  // memoryless
  void Sample(std::span<float> out) override;

 private:
  GaussianNoiseConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<float> normal_;
};

}  // namespace col::actors
