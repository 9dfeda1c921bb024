#include "deploy/env/checkpoint_policy.h"

#include <filesystem>

#include "actors/network_policy.h"
#include "learner/train/metrics.h"

namespace col::deploy {

Result<std::unique_ptr<Policy>> LoadCheckpointPolicy(const std::string& run_dir,
                                                     const EnvironmentSpec& spec) {
  const std::string path =
      (std::filesystem::path(run_dir) / "checkpoints" / "learner.ckpt").string();
  if (!std::filesystem::exists(path)) {
    return NotFound(path +
                    ": no learner checkpoint (col-train and col-learner write one at the "
                    "end of a run and every --checkpoint-every steps)");
  }
  COL_ASSIGN_OR_RETURN(const LearnerCheckpoint ck, learner::ReadLearnerCheckpoint(path));
  const Status fits = spec.CheckCompatible(ck.env());
  if (!fits.ok()) return InvalidArgument(path + ": trained for " + fits.message());
  auto policy = std::make_unique<actors::NetworkPolicy>();
  COL_RETURN_IF_ERROR(policy->LoadWeights(ck.actor()).WithContext(path));
  return std::unique_ptr<Policy>(std::move(policy));
}

}  // namespace col::deploy
