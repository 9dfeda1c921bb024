// The policy of a training run folder: the actor network that col-train or
// col-learner saved in RUN_DIR/checkpoints/learner.ckpt, behind the actors'
// NetworkPolicy. A free function: safe for concurrent use.
#pragma once

#include <memory>
#include <string>

#include "idl/base/status.h"
#include "idl/core/environment_spec.h"
#include "idl/core/policy.h"

namespace col::deploy {

// Reads RUN_DIR/checkpoints/learner.ckpt and builds its actor for `spec`.
// NotFound when the run folder has no learner checkpoint, DataLoss when it is
// corrupt, InvalidArgument when it was trained for another environment.
Result<std::unique_ptr<Policy>> LoadCheckpointPolicy(const std::string& run_dir,
                                                     const EnvironmentSpec& spec);

}  // namespace col::deploy
