#include "actors/pilot/scripted_input.h"

#include <vector>

namespace col::pilot {

Result<std::unique_ptr<ScriptedInput>> ScriptedInput::Create(const std::string& env_name,
                                                             const ScriptedInputConfig& config) {
  COL_ASSIGN_OR_RETURN(auto expert, envsim::MakeExpert(env_name, config.expert));
  return std::unique_ptr<ScriptedInput>(new ScriptedInput(std::move(expert), config));
}

PilotIntent ScriptedInput::Frame(const PilotView& view, std::span<float> action) {
  const LiveStep& s = view.live->step();
  if (!episode_ || *episode_ != s.episode_id()) {
    // A new episode on the screen: the expert's own streams (noise) restart.
    episode_ = s.episode_id();
    expert_->Reset(s.seed());
  }
  const std::vector<float> obs(s.next_obs().begin(), s.next_obs().end());
  expert_->Act(obs, action);
  PilotIntent intent;
  if (view.released) {
    intent.quit = view.steps_since_release >= config_.watch_after_steps;
    return intent;
  }
  if (!view.holding && !asked_ && view.watched_steps >= config_.take_after_steps) {
    intent.take_control = true;
    intent.max_steps = config_.hold_steps;
    asked_ = true;
  }
  if (view.holding && config_.hold_steps > 0 && view.hold_steps >= config_.hold_steps) {
    intent.give_back = true;
  }
  return intent;
}

}  // namespace col::pilot
