// Actor (Acme's name): what acts in an EnvironmentLoop, in col-train and in
// col-actor alike. It selects actions with the newest policy it has (a
// NetworkPolicy built from the learner's snapshots), observes every step into
// its adder (which sends chunks through a ReplayClient), and updates its policy
// from a VariableClient between steps. Exploration noise is the loop's, seeded
// per episode. Not thread-safe: one owner (the stepping thread).
#pragma once

#include <cstdint>
#include <span>

#include "actors/adder.h"
#include "actors/network_policy.h"
#include "idl/base/status.h"
#include "idl/core/variable_client.h"

namespace col::actors {

class Actor {
 public:
  // `variables` and `adder` outlive the actor; `adder` may be null (an actor
  // that only evaluates).
  Actor(VariableClient* variables, ChunkAdder* adder) : variables_(variables), adder_(adder) {}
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
  // Sends partial chunks (before evaluation, a checkpoint, shutdown).
  Status Flush() { return adder_ != nullptr ? adder_->Flush() : Status::Ok(); }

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

 private:
  VariableClient* variables_;
  ChunkAdder* adder_;
  NetworkPolicy policy_;
  uint64_t learner_step_ = 0;
  double publish_time_ = 0;
  uint64_t weights_received_ = 0;
  uint64_t weights_refused_ = 0;
};

}  // namespace col::actors
