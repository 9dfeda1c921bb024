#include "actors/network_policy.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "learner/nn/finite.h"
#include "learner/nn/policy.h"

namespace col::actors {

NetworkPolicy::NetworkPolicy() = default;
NetworkPolicy::~NetworkPolicy() = default;

void NetworkPolicy::Act(std::span<const float> obs, std::span<float> action) {
  // A network of other shapes (a first snapshot from the wire decides them) acts
  // as no network: zeros, not a failed REQUIRES inside PolicyNetwork::Act.
  if (net_ == nullptr || static_cast<int>(obs.size()) != net_->obs_dim() ||
      static_cast<int>(action.size()) != net_->action_dim()) {
    if (net_ != nullptr && shape_warning_.ShouldLog("shape")) {
      spdlog::error(
          "policy network {} does not fit observations of {} and actions of {}: acting "
          "with zeros",
          net_->architecture(), obs.size(), action.size());
    }
    std::fill(action.begin(), action.end(), 0.0f);
    return;
  }
  net_->Act(obs, action);
}

std::span<const float> NetworkPolicy::action_std() const {
  return net_ != nullptr ? net_->action_std() : std::span<const float>();
}

Status NetworkPolicy::LoadWeights(const WeightSnapshot& snapshot) {
  COL_RETURN_IF_ERROR(learner::nn::CheckFinite(snapshot));
  if (net_ == nullptr) {
    COL_ASSIGN_OR_RETURN(net_, learner::nn::PolicyNetwork::FromSnapshot(snapshot));
  } else {
    COL_RETURN_IF_ERROR(net_->Load(snapshot));
  }
  version_ = snapshot.version();
  return Status::Ok();
}

}  // namespace col::actors
