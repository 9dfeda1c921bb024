#include "actors/pilot/live_replica.h"

#include <algorithm>
#include <cmath>

namespace col::pilot {

Result<std::unique_ptr<LiveReplica>> LiveReplica::Create(const std::string& env_name) {
  COL_ASSIGN_OR_RETURN(auto env, envsim::MakeEnvironment(env_name));
  return std::unique_ptr<LiveReplica>(new LiveReplica(std::move(env)));
}

LiveReplica::LiveReplica(std::unique_ptr<envsim::Environment> env)
    : env_(std::move(env)), obs_(static_cast<size_t>(env_->spec().obs_dim)) {}

bool LiveReplica::Check(const std::vector<float>& replica,
                        const google::protobuf::RepeatedField<float>& streamed) {
  double error = replica.size() == static_cast<size_t>(streamed.size()) ? 0 : INFINITY;
  for (size_t i = 0; i < replica.size() && i < static_cast<size_t>(streamed.size()); ++i) {
    error = std::max(error, std::fabs(static_cast<double>(replica[i]) - streamed[i]));
  }
  if (!(error <= kTolerance)) {
    max_error_ = std::max(max_error_, error);
    if (!diverged_) {
      diverged_ = true;
      return false;
    }
  }
  return true;
}

LiveReplica::Event LiveReplica::Observe(const LiveStep& s) {
  const bool first_seen = !seen_any_;
  seen_any_ = true;
  const bool same_episode = s.episode_id() == episode_id_;
  const bool continues = synced_ && same_episode && s.step() == step_ + 1;
  const bool next_step = continues && !ended_;
  episode_id_ = s.episode_id();
  step_ = s.step();
  Event event = Event::kStepped;
  if (s.step() == 0) {
    env_->Reset(s.seed(), obs_);
    synced_ = true;
    ended_ = false;
    diverged_ = false;
    max_error_ = 0;
    event = Event::kEpisodeStarted;
    if (!Check(obs_, s.obs())) event = Event::kDiverged;
  } else if (continues && ended_) {
    // The replica's episode ended and the actor's goes on: they differ.
    synced_ = false;
    if (diverged_) return Event::kWaiting;
    diverged_ = true;
    return Event::kDiverged;
  } else if (!next_step) {
    const bool was_synced = synced_;
    synced_ = false;
    if (first_seen) return Event::kJoinedMidEpisode;
    return was_synced ? Event::kLostStep : Event::kWaiting;
  }
  if (s.action_size() != env_->spec().action_dim) {
    synced_ = false;
    return Event::kLostStep;
  }
  const envsim::StepResult r =
      env_->Step({s.action().data(), static_cast<size_t>(s.action().size())}, obs_);
  ended_ = r.terminated || r.truncated;
  if (!Check(obs_, s.next_obs())) return Event::kDiverged;
  if (ended_ != (s.terminal() || s.truncated()) && !diverged_) {
    diverged_ = true;
    return Event::kDiverged;
  }
  return event;
}

}  // namespace col::pilot
