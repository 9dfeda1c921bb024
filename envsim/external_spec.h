// External environments: tasks that step outside col's C++ registry (a Python
// object run by col.RemoteActor), described to col-replay and col-learner by a
// name that carries their spec:
//   external:LABEL:obs=N:act=M:low=A[,A...]:high=B[,B...]:steps=T
// One low/high value applies to every action dimension; a list gives one per
// dimension. The name is the spec's name, so it round-trips (the chunks, demo
// files and checkpoints of such a run carry it). Pure functions: safe from any
// thread.
#pragma once

#include <string>

#include "idl/base/status.h"
#include "idl/core/environment_spec.h"

namespace col::envsim {

inline constexpr char kExternalPrefix[] = "external:";

// True when `name` starts with "external:".
bool IsExternalEnvName(const std::string& name);

// The spec an external name describes; InvalidArgument names the bad part.
Result<EnvironmentSpec> ParseExternalEnvName(const std::string& name);

// The external name of `label` with these dims, bounds and time limit (the
// inverse of ParseExternalEnvName). InvalidArgument when the label is empty or
// holds ':', or the dims or bounds are not a valid spec.
Result<std::string> ExternalEnvName(const std::string& label, int obs_dim, int action_dim,
                                    const std::vector<float>& low, const std::vector<float>& high,
                                    int max_episode_steps);

}  // namespace col::envsim
