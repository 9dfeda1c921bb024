// col-train's composition root: the whole CoL run in one process, wired from
// the same role objects col-launch spreads over processes: envsim environments,
// an actors::Actor in an EnvironmentLoop whose adder inserts through a
// LocalReplayClient into a replay::ReplayTable, and the learner::Learner, whose
// weights the actor pulls through a LocalVariableClient. The schedule (env_steps_per_cycle
// env steps, then updates_per_env_step updates per step) holds the
// update-to-data ratio that the replay's rate limiter holds across processes.
// Not thread-safe: one owner, RunTraining on one thread.
#pragma once

#include <atomic>
#include <string>

#include "idl/base/status.h"
#include "learner/train/train_config.h"

namespace col::train {

// Runs the configured training to the end, or until `*stop` becomes true (then it
// checkpoints and returns Cancelled). Writes the run folder as documented in
// docs/operations.md; `resolved_config_text` is saved there as config.toml.
Status RunTraining(const learner::TrainConfig& config, const std::string& resolved_config_text,
                   const std::atomic<bool>* stop = nullptr);

}  // namespace col::train
