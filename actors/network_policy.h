// NetworkPolicy: the actor-side Policy backed by the learner's policy network,
// built from the first weight snapshot it is given. Not thread-safe: one owner.
#pragma once

#include <memory>

#include "idl/base/log.h"
#include "idl/core/policy.h"

namespace col::learner::nn {
class PolicyNetwork;
}

namespace col::actors {

class NetworkPolicy : public Policy {
 public:
  NetworkPolicy();
  ~NetworkPolicy() override;

  // Before the first snapshot, and when obs or action is not the network's size
  // (logged once a minute): writes zeros (callers wait for weights first).
  // LoadWeights refuses a snapshot with a non-finite value (learner/nn/finite.h) and
  // keeps the weights in use.
  void Act(std::span<const float> obs, std::span<float> action) override;
  Status LoadWeights(const WeightSnapshot& snapshot) override;
  uint64_t version() const override { return version_; }
  bool has_weights() const { return net_ != nullptr; }
  // The Gaussian policy's std per action dim (DAPG); empty for a deterministic one.
  std::span<const float> action_std() const;

 private:
  std::unique_ptr<learner::nn::PolicyNetwork> net_;
  uint64_t version_ = 0;
  EveryPeriod shape_warning_;
};

}  // namespace col::actors
