#include "replay/storage.h"

#include <algorithm>

namespace col::replay {

namespace {

size_t RoundUp(size_t n, size_t to) { return (n + to - 1) / to * to; }

}  // namespace

TransitionStorage::TransitionStorage(int obs_dim, int action_dim)
    : obs_dim_(obs_dim),
      action_dim_(action_dim),
      obs_offset_(32),  // after the HotRow
      next_obs_offset_(obs_offset_ + sizeof(float) * static_cast<size_t>(obs_dim)),
      action_offset_(next_obs_offset_ + sizeof(float) * static_cast<size_t>(obs_dim)),
      stride_(RoundUp(action_offset_ + sizeof(float) * static_cast<size_t>(action_dim), kLine)) {
  COL_CHECK(obs_dim > 0 && action_dim > 0);
  static_assert(sizeof(HotRow) <= 32);
}

void TransitionStorage::Resize(int64_t rows) {
  const auto n = static_cast<size_t>(rows);
  lines_.resize(n * (stride_ / kLine));
  actor_id_.resize(n);
  episode_id_.resize(n);
  rows_ = rows;
}

void TransitionStorage::Write(int64_t slot, const RowSource& src, int64_t first, int64_t count,
                              uint64_t first_id) {
  COL_CHECK(slot >= 0 && count >= 0 && slot + count <= rows());
  COL_CHECK(first >= 0 && first + count <= src.num_rows);
  const auto s = static_cast<size_t>(slot);
  const auto f = static_cast<size_t>(first);
  const auto od = static_cast<size_t>(obs_dim_);
  const auto ad = static_cast<size_t>(action_dim_);
  for (size_t i = 0; i < static_cast<size_t>(count); ++i) {
    const size_t row = f + i;
    std::byte* r = Record(static_cast<int64_t>(s + i));
    HotRow h;
    h.item_id = src.item_ids ? src.item_ids[row] : first_id + i;
    h.policy_version = src.policy_versions ? src.policy_versions[row] : src.policy_version;
    h.reward = src.reward[row];
    h.terminal = src.terminal[row] ? 1 : 0;
    h.truncated = src.truncated[row] ? 1 : 0;
    std::memcpy(r, &h, sizeof(HotRow));
    std::memcpy(r + obs_offset_, src.obs + row * od, od * sizeof(float));
    std::memcpy(r + next_obs_offset_, src.next_obs + row * od, od * sizeof(float));
    std::memcpy(r + action_offset_, src.action + row * ad, ad * sizeof(float));
    actor_id_[s + i] = src.actor_ids ? src.actor_ids[row] : src.actor_id;
    episode_id_[s + i] = src.episode_ids ? src.episode_ids[row] : src.episode_id;
  }
}

void TransitionStorage::CopyToBatch(int64_t slot, int row, Batch* b) const {
  const auto r = static_cast<size_t>(row);
  const auto od = static_cast<size_t>(obs_dim_);
  const auto ad = static_cast<size_t>(action_dim_);
  const std::byte* rec = Record(slot);
  std::memcpy(&b->obs[r * od], rec + obs_offset_, od * sizeof(float));
  std::memcpy(&b->next_obs[r * od], rec + next_obs_offset_, od * sizeof(float));
  std::memcpy(&b->action[r * ad], rec + action_offset_, ad * sizeof(float));
  HotRow h;
  std::memcpy(&h, rec, sizeof(HotRow));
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
