#include "actors/adder.h"

#include "idl/base/nonce.h"

namespace col::actors {

uint64_t NewIncarnation() { return NewNonce(); }

ChunkAdder::ChunkAdder(uint32_t actor_id, const EnvironmentSpec& spec, int slots,
                       AdderConfig config, Sink sink)
    : actor_id_(actor_id),
      spec_(spec),
      spec_proto_(spec.ToProto()),
      config_(config),
      sink_(std::move(sink)),
      open_(static_cast<size_t>(slots)) {
  COL_CHECK(slots > 0);
  COL_CHECK(config_.chunk_steps > 0);
}

Status ChunkAdder::Add(int slot, uint64_t episode_id, const Step& step) {
  COL_CHECK(slot >= 0 && slot < static_cast<int>(open_.size()));
  COL_CHECK(static_cast<int>(step.obs.size()) == spec_.obs_dim);
  COL_CHECK(static_cast<int>(step.next_obs.size()) == spec_.obs_dim);
  COL_CHECK(static_cast<int>(step.action.size()) == spec_.action_dim);
  Open& o = open_[static_cast<size_t>(slot)];
  if (o.active && o.episode_id != episode_id) {
    // A new episode in this slot without an end step (the episode was aborted).
    COL_RETURN_IF_ERROR(Send(o));
  }
  if (!o.active) {
    if (o.episode_id != episode_id) o.next_step = 0;
    o.chunk.Clear();
    *o.chunk.mutable_env() = spec_proto_;
    o.chunk.set_actor_id(actor_id_);
    o.chunk.set_incarnation(config_.incarnation);
    o.chunk.set_episode_id(episode_id);
    o.chunk.set_first_step(o.next_step);
    o.chunk.set_policy_version(step.policy_version);
    o.episode_id = episode_id;
    o.opened = std::chrono::steady_clock::now();
    o.active = true;
  }
  TransitionChunk& c = o.chunk;
  const int n = static_cast<int>(c.num_steps());
  if (c.step_policy_version_size() == 0 && step.policy_version != c.policy_version()) {
    for (int i = 0; i < n; ++i) c.add_step_policy_version(c.policy_version());
  }
  if (c.step_policy_version_size() > 0) c.add_step_policy_version(step.policy_version);
  c.mutable_obs()->Add(step.obs.begin(), step.obs.end());
  c.mutable_action()->Add(step.action.begin(), step.action.end());
  c.add_reward(step.reward);
  c.mutable_next_obs()->Add(step.next_obs.begin(), step.next_obs.end());
  c.add_terminal(step.terminal);
  c.add_truncated(step.truncated);
  c.set_num_steps(static_cast<uint32_t>(n + 1));
  ++o.next_step;
  ++steps_added_;
  const bool episode_over = step.terminal || step.truncated;
  if (episode_over || static_cast<int>(c.num_steps()) >= config_.chunk_steps) {
    Status s = Send(o);
    if (episode_over) o.next_step = 0;
    return s;
  }
  return Status::Ok();
}

Status ChunkAdder::Skip(int slot, uint64_t episode_id, uint32_t* index) {
  COL_CHECK(slot >= 0 && slot < static_cast<int>(open_.size()));
  Open& o = open_[static_cast<size_t>(slot)];
  // A chunk of an earlier episode, or this episode's steps before the skipped one.
  Status s = o.active ? Send(o) : Status::Ok();
  if (o.episode_id != episode_id) {
    o.episode_id = episode_id;
    o.next_step = 0;
  }
  *index = o.next_step++;
  return s;
}

Status ChunkAdder::Send(Open& o) {
  o.active = false;
  if (o.chunk.num_steps() == 0) return Status::Ok();
  o.chunk.set_sequence(sequence_++);
  o.chunk.set_steps_before(steps_sent_);
  steps_sent_ += o.chunk.num_steps();
  return sink_(std::move(o.chunk));
}

Status ChunkAdder::FlushIfDue(std::chrono::steady_clock::time_point now) {
  for (Open& o : open_) {
    if (o.active && now - o.opened >= config_.flush_period) COL_RETURN_IF_ERROR(Send(o));
  }
  return Status::Ok();
}

Status ChunkAdder::Flush() {
  for (Open& o : open_) {
    if (o.active) COL_RETURN_IF_ERROR(Send(o));
  }
  return Status::Ok();
}

}  // namespace col::actors
