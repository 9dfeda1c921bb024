#include "actors/noise/gaussian.h"

namespace col::actors {

GaussianNoise::GaussianNoise(const GaussianNoiseConfig& config)
    : config_(config), rng_(config.seed), normal_(0.0f, config.sigma) {}

void GaussianNoise::Sample(std::span<float> out) {
  for (float& x : out) x = normal_(rng_);
}

}  // namespace col::actors
