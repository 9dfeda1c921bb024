// Actor (Acme's name): what acts in an EnvironmentLoop, in col-train and in
// col-actor alike. It selects actions with the newest policy it has (a
// NetworkPolicy built from the learner's snapshots), observes every step into
// its adder (which sends chunks through a ReplayClient), and updates its policy
// from a VariableClient between steps. Exploration noise is the loop's, seeded
// per episode. A step a pilot drove (a human intervention) goes to its
// intervention adder instead, for the expert buffer, and the chunk adder skips
// it. Not thread-safe: one owner (the stepping thread).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "actors/adder.h"
#include "actors/intervention_adder.h"
#include "actors/network_policy.h"
#include "idl/base/status.h"
#include "idl/core/variable_client.h"

namespace col::actors {

class Actor {
 public:
  // `variables`, `adder` and `interventions` outlive the actor; `adder` may be
  // null (an actor that only evaluates), `interventions` too (no pilot flies it).
  Actor(VariableClient* variables, ChunkAdder* adder, InterventionAdder* interventions = nullptr)
      : variables_(variables), adder_(adder), interventions_(interventions) {}
  Actor(const Actor&) = delete;
  Actor& operator=(const Actor&) = delete;

  // The deterministic action of the policy in use (zeros before the first weights).
  void SelectAction(std::span<const float> obs, std::span<float> action) {
    policy_.Act(obs, action);
  }
  // Records one step of env slot `slot`'s episode `episode_id` (no adder: nothing).
  Status Observe(int slot, uint64_t episode_id, const Step& step) {
    return adder_ != nullptr ? adder_->Add(slot, episode_id, step) : Status::Ok();
  }
  // Records a step of env slot `slot` that pilot `pilot` drove: the chunk adder
  // skips it (the episode's other steps keep their indices) and the
  // intervention adder takes it. REQUIRES: both adders.
  Status ObserveIntervention(int slot, uint64_t episode_id, const Step& step,
                             const std::string& pilot);
  // Sends the open intervention segment (control went back to the policy).
  Status FlushInterventions() {
    return interventions_ != nullptr ? interventions_->Flush() : Status::Ok();
  }
  // Sends partial chunks and segments (before evaluation, a checkpoint, shutdown).
  Status Flush() {
    COL_RETURN_IF_ERROR(FlushInterventions());
    return adder_ != nullptr ? adder_->Flush() : Status::Ok();
  }

  // Swaps in the newest weights the variable client has. Ok(true) when new
  // weights are in use; a snapshot that does not fit is refused (logged,
  // counted) and the old weights stay.
  Result<bool> Update();

  bool has_weights() const { return policy_.has_weights(); }
  // The policy's own std per action dim (a Gaussian policy, DAPG), else empty.
  std::span<const float> action_std() const { return policy_.action_std(); }
  uint64_t policy_version() const { return policy_.version(); }
  // Learner step of the weights in use (for episode summaries).
  uint64_t learner_step() const { return learner_step_; }
  // Newest version seen by the variable client (the policy lag is the difference).
  uint64_t newest_version() const { return variables_->newest_version(); }
  // Publication time of the weights in use (Unix seconds; 0 in process).
  double weights_publish_time() const { return publish_time_; }
  uint64_t weights_received() const { return weights_received_; }
  uint64_t weights_refused() const { return weights_refused_; }
  ChunkAdder* adder() const { return adder_; }
  InterventionAdder* interventions() const { return interventions_; }

 private:
  VariableClient* variables_;
  ChunkAdder* adder_;
  InterventionAdder* interventions_;
  NetworkPolicy policy_;
  uint64_t learner_step_ = 0;
  uint64_t learner_incarnation_ = 0;  // of the weights acting now (WeightSnapshot)
  double publish_time_ = 0;
  uint64_t weights_received_ = 0;
  uint64_t weights_refused_ = 0;
};

}  // namespace col::actors
