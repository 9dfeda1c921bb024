#include "actors/actor.h"

#include <spdlog/spdlog.h>

namespace col::actors {

Result<bool> Actor::Update() {
  COL_ASSIGN_OR_RETURN(std::optional<WeightSnapshot> w, variables_->Poll());
  if (!w) return false;
  // Older versions only from a learner restarted from its checkpoint.
  if (policy_.has_weights() && w->learner_incarnation() == learner_incarnation_ &&
      w->version() < policy_.version()) {
    return false;
  }
  Status s = policy_.LoadWeights(*w);
  if (!s.ok()) {
    ++weights_refused_;
    spdlog::error("weights version {} refused: {}", w->version(), s.ToString());
    return false;
  }
  learner_step_ = w->learner_step();
  learner_incarnation_ = w->learner_incarnation();
  publish_time_ = w->publish_time();
  ++weights_received_;
  return true;
}

Status Actor::ObserveIntervention(int slot, uint64_t episode_id, const Step& step,
                                  const std::string& pilot) {
  COL_CHECK(adder_ != nullptr && interventions_ != nullptr);
  uint32_t index = 0;
  const Status skipped = adder_->Skip(slot, episode_id, &index);
  const Status added = interventions_->Add(episode_id, index, step, pilot);
  return skipped.ok() ? added : skipped;
}

}  // namespace col::actors
