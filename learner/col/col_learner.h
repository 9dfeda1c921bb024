// The CoL family's actor-critic learner: actor, critic, their Polyak targets and
// Adam states, updated one batch at a time with the configured losses
// (learner/col/config.h, formulas in docs/learner.md). Not thread-safe: one
// owner (the learner service's training thread).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "idl/base/status.h"
#include "idl/core/batch.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/weights.pb.h"
#include "learner/algorithm.h"
#include "learner/col/config.h"

namespace col::learner {

class CoLLearner final : public Algorithm {
 public:
  // Builds and initialises the networks (seeded by config.seed; targets copy
  // the online networks). Sets Eigen's thread count to config.threads.
  static Result<std::unique_ptr<CoLLearner>> Create(const CoLConfig& config, int obs_dim,
                                                    int action_dim);
  ~CoLLearner() override;
  CoLLearner(const CoLLearner&) = delete;
  CoLLearner& operator=(const CoLLearner&) = delete;

  // One gradient step on `batch` with the phase's loss, then Polyak averaging
  // of both targets. A batch with the wrong dims or inconsistent array sizes is
  // an InvalidArgument error naming the field; nothing changes then. A phase
  // whose loss is kNone does nothing (stats zeroed, steps not counted).
  Status Update(const Batch& batch, Phase phase, UpdateStats* stats) override;

  // The actor's weights, named "actor/<layer>/{w,b}", with dims and step set.
  WeightSnapshot ActorSnapshot() const override;

  // Networks, targets, Adam moments and step counters. The caller fills env and
  // config. Restoring it into a learner of the same config resumes bit-for-bit.
  void SaveCheckpoint(LearnerCheckpoint* checkpoint) const override;
  // All or nothing: on error (architecture or tensor mismatch) nothing changes.
  Status LoadCheckpoint(const LearnerCheckpoint& checkpoint) override;

  const CoLConfig& config() const;
  int obs_dim() const;
  int action_dim() const;
  // Gradient steps taken, all phases.
  uint64_t learner_step() const override;
  // Gradient steps taken in the pre-training phase.
  uint64_t pretrain_steps_done() const override;
  // config.pretrain_steps, or 0 when the pre-training loss is kNone.
  uint64_t pretrain_steps_total() const override;
  // config.batch_size in both phases.
  int batch_size(Phase phase) const override;
  bool prioritized() const override;
  std::optional<double> InitialValue(std::span<const float> obs) const override;

 private:
  struct State;
  explicit CoLLearner(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace col::learner
