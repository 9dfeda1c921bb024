// Synthetic inputs for tests, benchmarks and `col-replay bench`: an env spec of
// the lander's shape and random but valid chunks and demo episodes.
// Free functions: safe for concurrent use.
#pragma once

#include <cstdint>

#include "idl/proto/demos.pb.h"
#include "idl/proto/spec.pb.h"
#include "idl/proto/transitions.pb.h"

namespace col::replay {

// "lunar-lander-continuous": obs 8, action 2 in [-1, 1], 1000 steps.
EnvSpec LanderSpec();

// A valid chunk of `steps` transitions with values drawn from `seed`; the last
// step of an episode is terminal when `terminal_last`.
TransitionChunk SyntheticChunk(const EnvSpec& env, uint32_t steps, uint64_t seed,
                               uint32_t actor_id = 0, uint64_t sequence = 0,
                               bool terminal_last = false);

// A valid demonstrated episode of `steps` transitions.
DemoEpisode SyntheticEpisode(const EnvSpec& env, uint32_t steps, uint64_t seed);

}  // namespace col::replay
