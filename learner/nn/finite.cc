#include "learner/nn/finite.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace col::learner::nn {
namespace {

Status CheckTensors(const google::protobuf::RepeatedPtrField<Tensor>& tensors,
                    const std::string& where) {
  for (const Tensor& t : tensors) {
    const auto bad =
        std::find_if(t.data().begin(), t.data().end(), [](float x) { return !std::isfinite(x); });
    if (bad != t.data().end()) {
      return InvalidArgument(where + "tensor " + t.name() + " holds a non-finite value (" +
                             std::to_string(*bad) + ") at index " +
                             std::to_string(bad - t.data().begin()));
    }
  }
  return Status::Ok();
}

}  // namespace

Status CheckFinite(const WeightSnapshot& snapshot) {
  COL_RETURN_IF_ERROR(CheckTensors(snapshot.tensors(), ""));
  for (float x : snapshot.action_log_std()) {
    if (!std::isfinite(x)) return InvalidArgument("action_log_std holds a non-finite value");
  }
  if (!std::isfinite(snapshot.obs_clip())) return InvalidArgument("obs_clip is not finite");
  return Status::Ok();
}

Status CheckFinite(const LearnerCheckpoint& ck) {
  for (const WeightSnapshot* w :
       {&ck.actor(), &ck.critic(), &ck.actor_target(), &ck.critic_target()}) {
    COL_RETURN_IF_ERROR(CheckFinite(*w));
  }
  for (const auto& [adam, name] :
       {std::pair{&ck.actor_adam(), "actor"}, std::pair{&ck.critic_adam(), "critic"}}) {
    COL_RETURN_IF_ERROR(CheckTensors(adam->m(), std::string(name) + " Adam first moment "));
    COL_RETURN_IF_ERROR(CheckTensors(adam->v(), std::string(name) + " Adam second moment "));
  }
  return Status::Ok();
}

}  // namespace col::learner::nn
