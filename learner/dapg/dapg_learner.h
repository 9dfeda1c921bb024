// DapgLearner: the paper's DAPG baseline behind the Learner's Algorithm
// interface. Pre-training: behaviour cloning of the Gaussian policy's mean on
// expert batches (MSE, Adam). Training: one update is one DAPG iteration on a
// batch of complete on-policy trajectories in order (every transition once):
// GAE over the value baseline, whitened advantages, the demonstrations'
// pseudo-advantage lambda0 * lambda1^k, the natural gradient by conjugate
// gradient on Fisher-vector products, the step sqrt(delta / g'F^-1 g), then the
// baseline's refit. Formulas and what differs from the authors' code:
// docs/learner.md, "DAPG". Not thread-safe: one owner.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "idl/core/batch.h"
#include "learner/algorithm.h"
#include "learner/dapg/config.h"

namespace col::learner {

class DapgLearner final : public Algorithm {
 public:
  // Builds and initialises the policy and the baseline (seeded by
  // config.seed). `demonstrations` holds every demonstration transition
  // (obs and action are used; size 0: none, then DAPG is plain NPG and there is
  // no pre-training). InvalidArgument names a bad config field or a
  // demonstration batch of the wrong dims.
  static Result<std::unique_ptr<DapgLearner>> Create(const DapgConfig& config, int obs_dim,
                                                     int action_dim, const Batch& demonstrations);
  ~DapgLearner() override;
  DapgLearner(const DapgLearner&) = delete;
  DapgLearner& operator=(const DapgLearner&) = delete;

  // kPretrain: one BC step on the batch. kTrain: one DAPG iteration; the batch
  // must be agent rows forming complete episodes (InvalidArgument otherwise).
  // Stats: loss_bc the mean's MSE to the batch's (pre-training) or the
  // demonstrations' actions (training, after the step); loss_q the baseline's
  // MSE to the returns before its refit; loss_actor the step's mean
  // KL(old || new); q_mean the mean baseline value.
  Status Update(const Batch& batch, Phase phase, UpdateStats* stats) override;

  // The mean network as "actor/<layer>/{w,b}" with action_log_std set.
  WeightSnapshot ActorSnapshot() const override;
  // Policy (with its log std), BC Adam, baseline and its Adam, counters, RNG.
  void SaveCheckpoint(LearnerCheckpoint* checkpoint) const override;
  Status LoadCheckpoint(const LearnerCheckpoint& checkpoint) override;

  uint64_t learner_step() const override;
  uint64_t pretrain_steps_done() const override;
  // bc_epochs x max(1, demo transitions / bc_batch_size); 0 without demonstrations.
  uint64_t pretrain_steps_total() const override;
  // bc_batch_size for pre-training; 0 for training (the sampled trajectories).
  int batch_size(Phase phase) const override;
  bool prioritized() const override { return false; }

  const DapgConfig& config() const;
  // NPG iterations done (the k of lambda1^k).
  uint64_t iterations() const;
  // The current policy's parameters, flat (for tests).
  std::vector<double> FlatPolicy() const;

 private:
  struct State;
  explicit DapgLearner(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace col::learner
