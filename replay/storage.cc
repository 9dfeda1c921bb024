#include "replay/storage.h"

#include <algorithm>

namespace col::replay {

TransitionStorage::TransitionStorage(int obs_dim, int action_dim)
    : obs_dim_(obs_dim), action_dim_(action_dim) {
  COL_CHECK(obs_dim > 0 && action_dim > 0);
}

void TransitionStorage::Resize(int64_t rows) {
  const auto n = static_cast<size_t>(rows);
  obs_.resize(n * static_cast<size_t>(obs_dim_));
  action_.resize(n * static_cast<size_t>(action_dim_));
  next_obs_.resize(n * static_cast<size_t>(obs_dim_));
  hot_.resize(n);
  actor_id_.resize(n);
  episode_id_.resize(n);
}

void TransitionStorage::Write(int64_t slot, const RowSource& src, int64_t first, int64_t count,
                              uint64_t first_id) {
  COL_CHECK(slot >= 0 && count >= 0 && slot + count <= rows());
  COL_CHECK(first >= 0 && first + count <= src.num_rows);
  const auto s = static_cast<size_t>(slot);
  const auto f = static_cast<size_t>(first);
  const auto c = static_cast<size_t>(count);
  const auto od = static_cast<size_t>(obs_dim_);
  const auto ad = static_cast<size_t>(action_dim_);
  std::copy_n(src.obs + f * od, c * od, obs_.begin() + static_cast<ptrdiff_t>(s * od));
  std::copy_n(src.action + f * ad, c * ad, action_.begin() + static_cast<ptrdiff_t>(s * ad));
  std::copy_n(src.next_obs + f * od, c * od, next_obs_.begin() + static_cast<ptrdiff_t>(s * od));
  for (size_t i = 0; i < c; ++i) {
    HotRow& h = hot_[s + i];
    h.item_id = src.item_ids ? src.item_ids[f + i] : first_id + i;
    h.policy_version = src.policy_versions ? src.policy_versions[f + i] : src.policy_version;
    h.reward = src.reward[f + i];
    h.terminal = src.terminal[f + i] ? 1 : 0;
    h.truncated = src.truncated[f + i] ? 1 : 0;
    actor_id_[s + i] = src.actor_ids ? src.actor_ids[f + i] : src.actor_id;
    episode_id_[s + i] = src.episode_ids ? src.episode_ids[f + i] : src.episode_id;
  }
}

void TransitionStorage::CopyToBatch(int64_t slot, int row, Batch* b) const {
  const auto s = static_cast<size_t>(slot);
  const auto r = static_cast<size_t>(row);
  const auto od = static_cast<size_t>(obs_dim_);
  const auto ad = static_cast<size_t>(action_dim_);
  // Plain loops: rows are a few floats, where a memmove call costs more than the copy.
  const float* src_obs = &obs_[s * od];
  const float* src_next = &next_obs_[s * od];
  float* dst_obs = &b->obs[r * od];
  float* dst_next = &b->next_obs[r * od];
  for (size_t i = 0; i < od; ++i) {
    dst_obs[i] = src_obs[i];
    dst_next[i] = src_next[i];
  }
  const float* src_action = &action_[s * ad];
  float* dst_action = &b->action[r * ad];
  for (size_t i = 0; i < ad; ++i) dst_action[i] = src_action[i];
  const HotRow& h = hot_[s];
  b->reward[r] = h.reward;
  b->terminal[r] = h.terminal;
  b->truncated[r] = h.truncated;
  b->item_id[r] = h.item_id;
  b->policy_version[r] = h.policy_version;
}

void TransitionStorage::AppendToBlock(int64_t slot, TransitionBlock* block) const {
  block->set_size(block->size() + 1);
  block->add_item_id(item_id(slot));
  for (int i = 0; i < obs_dim_; ++i) block->add_obs(obs(slot)[i]);
  for (int i = 0; i < action_dim_; ++i) block->add_action(action(slot)[i]);
  block->add_reward(reward(slot));
  for (int i = 0; i < obs_dim_; ++i) block->add_next_obs(next_obs(slot)[i]);
  block->add_terminal(terminal(slot));
  block->add_truncated(truncated(slot));
  block->add_actor_id(actor_id(slot));
  block->add_episode_id(episode_id(slot));
  block->add_policy_version(policy_version(slot));
}

RowSource RowSourceFromBlock(const TransitionBlock& block) {
  RowSource src;
  src.num_rows = block.size();
  src.obs = block.obs().data();
  src.action = block.action().data();
  src.reward = block.reward().data();
  src.next_obs = block.next_obs().data();
  src.terminal = block.terminal().data();
  src.truncated = block.truncated().data();
  src.policy_versions = block.policy_version().data();
  src.actor_ids = block.actor_id().data();
  src.episode_ids = block.episode_id().data();
  src.item_ids = block.item_id().data();
  return src;
}

}  // namespace col::replay
