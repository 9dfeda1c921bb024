// gym's scripted heuristic pilot for LunarLanderContinuous-v2 (SPEC.md §7): the
// expert that makes the lander's demonstrations. Stateless; an Expert made here
// is not thread-safe (one owner), LunarLanderHeuristic is a pure function.
#pragma once

#include <memory>
#include <span>

#include "envsim/expert.h"

namespace col::envsim {

// gym's heuristic(env, s) for the continuous lander, in numpy-1 double arithmetic;
// `action` gets [main, lateral] in [-1, 1]. REQUIRES: obs.size() == 8, action.size() == 2.
void LunarLanderHeuristic(std::span<const float> obs, std::span<float> action);

// The heuristic as an Expert (Reset does nothing: it has no state or noise).
std::unique_ptr<Expert> MakeLunarLanderExpert();

}  // namespace col::envsim
