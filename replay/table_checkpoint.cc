// The checkpoint half of ReplayTable (replay/table.h): ToCheckpoint writes both
// buffers, the selector state and every counter into a ReplayCheckpoint, and
// Restore checks one and swaps it in. replay/checkpoint.h puts it in a file.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <sstream>

#include "replay/storage.h"
#include "replay/table.h"

namespace col::replay {

namespace {

using Clock = std::chrono::steady_clock;

Status CheckBlock(const TransitionBlock& b, const EnvSpec& env, uint64_t next_item_id,
                  const char* name) {
  const uint64_t n = b.size(), od = env.obs_dim(), ad = env.action_dim();
  auto bad = [&](const char* field, uint64_t got, uint64_t want) {
    return DataLoss(std::string("replay checkpoint: ") + name + " block " + field + " has " +
                    std::to_string(got) + " values, expected " + std::to_string(want));
  };
  if (static_cast<uint64_t>(b.item_id_size()) != n) return bad("item_id", b.item_id_size(), n);
  if (static_cast<uint64_t>(b.obs_size()) != n * od) return bad("obs", b.obs_size(), n * od);
  if (static_cast<uint64_t>(b.action_size()) != n * ad) {
    return bad("action", b.action_size(), n * ad);
  }
  if (static_cast<uint64_t>(b.reward_size()) != n) return bad("reward", b.reward_size(), n);
  if (static_cast<uint64_t>(b.next_obs_size()) != n * od) {
    return bad("next_obs", b.next_obs_size(), n * od);
  }
  if (static_cast<uint64_t>(b.terminal_size()) != n) return bad("terminal", b.terminal_size(), n);
  if (static_cast<uint64_t>(b.truncated_size()) != n) {
    return bad("truncated", b.truncated_size(), n);
  }
  if (static_cast<uint64_t>(b.actor_id_size()) != n) return bad("actor_id", b.actor_id_size(), n);
  if (static_cast<uint64_t>(b.episode_id_size()) != n) {
    return bad("episode_id", b.episode_id_size(), n);
  }
  if (static_cast<uint64_t>(b.policy_version_size()) != n) {
    return bad("policy_version", b.policy_version_size(), n);
  }
  for (int i = 0; i < b.item_id_size(); ++i) {
    if (b.item_id(i) >= next_item_id || (i > 0 && b.item_id(i) <= b.item_id(i - 1))) {
      return DataLoss(std::string("replay checkpoint: ") + name + " block item ids are not " +
                      "ascending below next_item_id at row " + std::to_string(i));
    }
  }
  return Status::Ok();
}

}  // namespace

std::vector<ItemRef> ReplayTable::ItemsLocked() const {
  std::vector<ItemRef> items;
  items.reserve(static_cast<size_t>(expert_->size() + agent_->size()));
  for (int64_t i = 0; i < expert_->size(); ++i) {
    items.push_back({BUFFER_EXPERT, i, expert_->storage().item_id(i)});
  }
  for (int64_t i = 0; i < agent_->size(); ++i) {
    const int64_t slot = agent_->SlotAt(i);
    items.push_back({BUFFER_AGENT, slot, agent_->storage().item_id(slot)});
  }
  return items;
}

ReplayCheckpoint ReplayTable::ToCheckpoint() const {
  MutexLock lock(&mu_);
  ReplayCheckpoint c;
  *c.mutable_env() = env_;
  for (int64_t i = 0; i < expert_->size(); ++i) {
    expert_->storage().AppendToBlock(i, c.mutable_expert());
  }
  for (int64_t i = 0; i < agent_->size(); ++i) {
    agent_->storage().AppendToBlock(agent_->SlotAt(i), c.mutable_agent());
  }
  c.set_agent_capacity(static_cast<uint32_t>(agent_->capacity()));
  c.set_agent_head(static_cast<uint32_t>(agent_->head()));
  c.set_next_item_id(next_item_id_);
  c.set_selector(std::string(selector_->name()));
  selector_->SaveState(ItemsLocked(), c.mutable_priorities());
  c.set_inserts_total(inserts_total_);
  c.set_samples_total(samples_total_);
  c.set_limiter_inserts(limiter_.inserts());
  c.set_limiter_samples(limiter_.samples());
  duplicates_.Save(c.mutable_chunk_streams());
  horizons_.Save(c.mutable_stream_horizons());
  std::ostringstream rng;
  rng << rng_;
  c.set_rng_state(rng.str());
  for (const auto& [reason, count] : rejected_) (*c.mutable_rejected())[reason] = count;
  c.set_stale_priority_updates(stale_priority_updates_);
  c.set_batches_served(batches_served_);
  c.set_evicted_total(agent_->evicted() + evicted_before_restore_);
  return c;
}

Status ReplayTable::Restore(const ReplayCheckpoint& c) {
  const EnvSpec& e = c.env();
  if (e.name() != env_.name() || e.obs_dim() != env_.obs_dim() ||
      e.action_dim() != env_.action_dim()) {
    return FailedPrecondition("replay checkpoint is for env '" + e.name() + "' (obs_dim " +
                              std::to_string(e.obs_dim()) + ", action_dim " +
                              std::to_string(e.action_dim()) + "); this replay serves '" +
                              env_.name() + "' (obs_dim " + std::to_string(env_.obs_dim()) +
                              ", action_dim " + std::to_string(env_.action_dim()) + ")");
  }
  COL_RETURN_IF_ERROR(CheckBlock(c.expert(), env_, c.next_item_id(), "expert"));
  COL_RETURN_IF_ERROR(CheckBlock(c.agent(), env_, c.next_item_id(), "agent"));
  Rng rng;
  {
    std::istringstream in(c.rng_state());
    in >> rng;
    if (c.rng_state().empty() || in.fail()) {
      return DataLoss("replay checkpoint: rng_state is missing or unreadable");
    }
  }
  COL_ASSIGN_OR_RETURN(auto selector, MakeSelector(config_.selector));
  auto expert = std::make_unique<ExpertBuffer>(env_.obs_dim(), env_.action_dim());
  auto agent =
      std::make_unique<AgentBuffer>(env_.obs_dim(), env_.action_dim(), config_.agent_capacity);
  if (c.expert().size() > 0) expert->Append(RowSourceFromBlock(c.expert()), 0);
  if (c.agent_capacity() == config_.agent_capacity && c.agent_head() < c.agent_capacity()) {
    agent->StartAt(c.agent_head());
  }
  if (c.agent().size() > 0) agent->Append(RowSourceFromBlock(c.agent()), 0);
  if (agent->evicted() > 0) {
    spdlog::warn("replay restore: agent_capacity {} < {} checkpointed items, dropped the oldest {}",
                 config_.agent_capacity, c.agent().size(), agent->evicted());
  }

  MutexLock lock(&mu_);
  expert_ = std::move(expert);
  agent_ = std::move(agent);
  selector_ = std::move(selector);
  const std::vector<ItemRef> items = ItemsLocked();
  for (const ItemRef& item : items) selector_->Inserted(item.buffer, item.slot, item.item_id);
  if (c.selector() == selector_->name()) {
    selector_->RestoreState(items, c.priorities());
  } else {
    spdlog::warn(
        "replay restore: checkpoint used selector '{}', this replay uses '{}'; "
        "selector state starts fresh",
        c.selector(), selector_->name());
    selector_->RestoreState(items, PrioritySelectorState());
  }
  next_item_id_ = c.next_item_id();
  next_demo_episode_ = 0;
  for (int64_t i = 0; i < expert_->size(); ++i) {
    next_demo_episode_ = std::max(next_demo_episode_, expert_->storage().episode_id(i) + 1);
  }
  duplicates_.Restore(c.chunk_streams());
  horizons_.Restore(c.stream_horizons());
  limiter_.Restore(c.limiter_inserts(), c.limiter_samples());
  rng_ = rng;
  inserts_total_ = c.inserts_total();
  samples_total_ = c.samples_total();
  batches_served_ = c.batches_served();
  stale_priority_updates_ = c.stale_priority_updates();
  // agent_->evicted() already counts what a smaller capacity dropped.
  evicted_before_restore_ = c.evicted_total();
  rejected_.clear();
  for (const auto& [reason, count] : c.rejected()) rejected_[reason] = count;
  last_stats_inserts_ = inserts_total_;
  last_stats_samples_ = samples_total_;
  last_stats_time_ = Clock::now();
  lock.Unlock();
  can_sample_.notify_all();
  can_insert_.notify_all();
  return Status::Ok();
}

void ReplayTable::MarkDurable(const ReplayCheckpoint& checkpoint) {
  MutexLock lock(&mu_);
  horizons_.MarkDurable(checkpoint.stream_horizons());
}

std::vector<StreamHorizon> ReplayTable::Horizons() const {
  MutexLock lock(&mu_);
  return horizons_.Newest();
}

}  // namespace col::replay
