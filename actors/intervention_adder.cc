#include "actors/intervention_adder.h"

#include <utility>

namespace col::actors {

InterventionAdder::InterventionAdder(uint32_t actor_id, const EnvironmentSpec& spec,
                                     InterventionAdderConfig config, Sink sink)
    : actor_id_(actor_id),
      spec_(spec),
      spec_proto_(spec.ToProto()),
      config_(config),
      sink_(std::move(sink)) {
  COL_CHECK(config_.segment_steps > 0);
}

Status InterventionAdder::Add(uint64_t episode_id, uint32_t index, const Step& step,
                              const std::string& pilot) {
  COL_CHECK(static_cast<int>(step.obs.size()) == spec_.obs_dim);
  COL_CHECK(static_cast<int>(step.next_obs.size()) == spec_.obs_dim);
  COL_CHECK(static_cast<int>(step.action.size()) == spec_.action_dim);
  if (active_ && (open_.episode_id() != episode_id || next_index_ != index ||
                  open_.source() != "human:" + pilot)) {
    COL_RETURN_IF_ERROR(Send());
  }
  if (!active_) {
    open_.Clear();
    *open_.mutable_env() = spec_proto_;
    open_.set_source("human:" + pilot);
    open_.set_actor_id(actor_id_);
    open_.set_episode_id(episode_id);
    open_.set_first_step(index);
    open_.set_incarnation(config_.incarnation);
    return_ = 0.0;
    active_ = true;
  }
  DemoEpisode& e = *open_.mutable_episode();
  e.mutable_obs()->Add(step.obs.begin(), step.obs.end());
  e.mutable_action()->Add(step.action.begin(), step.action.end());
  e.add_reward(step.reward);
  e.mutable_next_obs()->Add(step.next_obs.begin(), step.next_obs.end());
  e.add_terminal(step.terminal);
  e.add_truncated(step.truncated);
  e.set_num_steps(e.num_steps() + 1);
  return_ += step.reward;
  next_index_ = index + 1;
  ++steps_added_;
  // The episode's end reason is its EpisodeSummary's; a segment leaves `end` unset.
  if (step.terminal || step.truncated || static_cast<int>(e.num_steps()) >= config_.segment_steps) {
    return Send();
  }
  return Status::Ok();
}

Status InterventionAdder::Send() {
  active_ = false;
  DemoEpisode& e = *open_.mutable_episode();
  if (e.num_steps() == 0) return Status::Ok();
  e.set_episode_return(return_);
  steps_sent_ += e.num_steps();
  ++segments_sent_;
  return sink_(std::move(open_));
}

Status InterventionAdder::Flush() { return active_ ? Send() : Status::Ok(); }

}  // namespace col::actors
