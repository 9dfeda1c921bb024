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
#include "learner/col/config.h"

namespace col::learner {

enum class Phase {
  kPretrain,  // uses config.pretrain_loss (batches are all expert)
  kTrain,     // uses config.train_loss
};

// What one Update measured, before its own gradient steps (except loss_actor,
// which is measured with the just-updated critic, as it is optimised). Terms
// are unweighted by their lambdas.
struct UpdateStats {
  double loss_q = 0;      // mean_i w_i (y_i - Q(s_i, a_i))^2
  double loss_actor = 0;  // -mean_i Q(s_i, pi(s_i))
  double loss_bc = 0;     // mean over BC samples and action dims of (pi(s) - a)^2
  double loss_l2_q = 0;   // sum W^2 / 2 over critic weight matrices
  double loss_l2_pi = 0;  // sum W^2 / 2 over actor weight matrices
  double q_mean = 0;      // mean_i Q(s_i, a_i)
  int expert_count = 0;   // expert rows in the batch
  bool critic_updated = false;
  bool actor_updated = false;
  std::vector<float> td_error;  // per row: y_i - Q(s_i, a_i) (empty if the critic was not used)
};

class CoLLearner {
 public:
  // Builds and initialises the networks (seeded by config.seed; targets copy
  // the online networks). Sets Eigen's thread count to config.threads.
  static Result<std::unique_ptr<CoLLearner>> Create(const CoLConfig& config, int obs_dim,
                                                    int action_dim);
  ~CoLLearner();
  CoLLearner(const CoLLearner&) = delete;
  CoLLearner& operator=(const CoLLearner&) = delete;

  // One gradient step on `batch` with the phase's loss, then Polyak averaging
  // of both targets. A batch with the wrong dims or inconsistent array sizes is
  // an InvalidArgument error naming the field; nothing changes then. A phase
  // whose loss is kNone does nothing (stats zeroed, steps not counted).
  Status Update(const Batch& batch, Phase phase, UpdateStats* stats);

  // The actor's weights, named "actor/<layer>/{w,b}", with dims and step set.
  WeightSnapshot ActorSnapshot() const;

  // Networks, targets, Adam moments and step counters. The caller fills env and
  // config. Restoring it into a learner of the same config resumes bit-for-bit.
  void SaveCheckpoint(LearnerCheckpoint* checkpoint) const;
  // All or nothing: on error (architecture or tensor mismatch) nothing changes.
  Status LoadCheckpoint(const LearnerCheckpoint& checkpoint);

  const CoLConfig& config() const;
  int obs_dim() const;
  int action_dim() const;
  // Gradient steps taken, all phases.
  uint64_t learner_step() const;
  // Gradient steps taken in the pre-training phase.
  uint64_t pretrain_steps_done() const;

 private:
  struct State;
  explicit CoLLearner(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace col::learner
