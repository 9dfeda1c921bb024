// Which exploration noise an actor uses, by name, and the factory that makes a
// freshly seeded one per episode (so an episode's noise depends only on its
// seed, and a resumed run replays it exactly). Plain functions: thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "actors/noise/interface.h"
#include "idl/base/status.h"

namespace col::actors {

struct NoiseConfig {
  // "gaussian", "ou" (Ornstein-Uhlenbeck), "none", or "policy": N(0, 1) that
  // the loop scales by the policy's own std (a Gaussian policy, DAPG).
  std::string kind = "gaussian";
  float sigma = 0.25f;     // Gaussian std / OU sigma
  float ou_theta = 0.15f;  // OU mean reversion
};

// InvalidArgument naming the field.
Status ValidateNoiseConfig(const NoiseConfig& config);

// A new noise process seeded with `seed`; nullptr for kind "none".
// REQUIRES: ValidateNoiseConfig(config).ok(), action_dim > 0.
std::unique_ptr<ActionNoise> MakeNoise(const NoiseConfig& config, int action_dim, uint64_t seed);

}  // namespace col::actors
