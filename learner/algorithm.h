// Algorithm: what the one Learner role (learner/learner.h) drives, one
// implementation per algorithm: CoLLearner (learner/col/, the CoL family of
// actor-critics) and DapgLearner (learner/dapg/, the paper's policy-gradient
// baseline). The Learner owns the schedule's plumbing (batches, priorities,
// snapshots, metrics); an Algorithm owns its networks, optimiser state and
// counters. Not thread-safe: one owner (the Learner's thread).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "idl/base/status.h"
#include "idl/core/batch.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/weights.pb.h"

namespace col::learner {

enum class Phase {
  kPretrain,  // learning from demonstrations only (batches are all expert)
  kTrain,     // the RL phase
};

// What one Update measured, before its own gradient steps (except loss_actor,
// which CoL measures with the just-updated critic, as it is optimised). Terms
// are unweighted by their lambdas. The metrics.csv columns come from these
// fields; DAPG fills them with its own quantities (docs/learner.md, "DAPG").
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

class Algorithm {
 public:
  virtual ~Algorithm() = default;

  // One update on `batch` in `phase`. A malformed batch is an InvalidArgument
  // error naming the field, and nothing changes then.
  virtual Status Update(const Batch& batch, Phase phase, UpdateStats* stats) = 0;

  // The acting policy's weights (tensors "actor/<layer>/{w,b}", dims and step set).
  virtual WeightSnapshot ActorSnapshot() const = 0;

  // Networks, optimiser state and counters; the caller fills env and run.
  // Restoring into an algorithm of the same config resumes bit-for-bit.
  virtual void SaveCheckpoint(LearnerCheckpoint* checkpoint) const = 0;
  // All or nothing: on error nothing changes.
  virtual Status LoadCheckpoint(const LearnerCheckpoint& checkpoint) = 0;

  // Updates taken, all phases.
  virtual uint64_t learner_step() const = 0;
  // Updates taken in the pre-training phase, and how many the schedule takes.
  virtual uint64_t pretrain_steps_done() const = 0;
  virtual uint64_t pretrain_steps_total() const = 0;
  // Transitions the Learner asks the replay for in one update of `phase`
  // (0: the caller's schedule says, as DAPG's on-policy iterations do).
  virtual int batch_size(Phase phase) const = 0;
  // Whether each update sends |TD error| priorities back to the replay.
  virtual bool prioritized() const = 0;
  // The algorithm's estimate of the discounted return (its gamma, the env's
  // reward units) from observation `obs` under its deterministic policy (CoL:
  // Q(s, pi(s)) / reward_scale), to set against evaluation episodes' discounted
  // returns. nullopt: the algorithm has none (DAPG), or `obs` has the wrong size.
  virtual std::optional<double> InitialValue(std::span<const float> obs) const {
    (void)obs;
    return std::nullopt;
  }
};

}  // namespace col::learner
