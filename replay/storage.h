// TransitionStorage: the rows the expert and agent buffers keep, addressed by
// slot, in structure-of-arrays form: one array each for obs, action, next_obs,
// actor id and episode id, and one array of 32-byte records for the per-row
// scalars a batch needs (item id, policy version, reward, flags), so that a
// random row costs four cache lines rather than eight (batch gathers are memory
// bound). Not thread-safe: one owner (a buffer, inside a ReplayTable's lock).
#pragma once

#include <cstdint>
#include <vector>

#include "idl/proto/checkpoint.pb.h"
#include "replay/batch.h"

namespace col::replay {

// Rows to copy in, as pointers into a validated TransitionChunk, DemoEpisode or
// TransitionBlock. Per-row arrays that are null take the scalar beside them.
struct RowSource {
  int64_t num_rows = 0;
  const float* obs = nullptr;       // num_rows * obs_dim
  const float* action = nullptr;    // num_rows * action_dim
  const float* reward = nullptr;    // num_rows
  const float* next_obs = nullptr;  // num_rows * obs_dim
  const bool* terminal = nullptr;   // num_rows
  const bool* truncated = nullptr;  // num_rows
  const uint64_t* policy_versions = nullptr;  // num_rows, or null: policy_version
  uint64_t policy_version = 0;
  const uint32_t* actor_ids = nullptr;  // num_rows, or null: actor_id
  uint32_t actor_id = 0;
  const uint64_t* episode_ids = nullptr;  // num_rows, or null: episode_id
  uint64_t episode_id = 0;
  const uint64_t* item_ids = nullptr;  // num_rows (restore), or null: first_id + row
};

class TransitionStorage {
 public:
  TransitionStorage(int obs_dim, int action_dim);

  int obs_dim() const { return obs_dim_; }
  int action_dim() const { return action_dim_; }
  // Rows allocated.
  int64_t rows() const { return static_cast<int64_t>(hot_.size()); }
  // Grows or shrinks the allocation to `rows`; kept rows keep their contents.
  void Resize(int64_t rows);

  // Copies rows [first, first + count) of `src` into slots [slot, slot + count).
  // Item ids come from src.item_ids or are first_id + (row - first).
  // REQUIRES: slot + count <= rows(), first + count <= src.num_rows.
  void Write(int64_t slot, const RowSource& src, int64_t first, int64_t count, uint64_t first_id);

  // Copies slot into row `row` of `batch` (data, item id, policy version;
  // buffer, probability and weight are the caller's). REQUIRES: batch sized.
  void CopyToBatch(int64_t slot, int row, Batch* batch) const;

  // Hints the CPU to start loading slot's row (batch gathers are memory bound).
  void Prefetch(int64_t slot) const {
    const auto s = static_cast<size_t>(slot);
    __builtin_prefetch(&obs_[s * static_cast<size_t>(obs_dim_)]);
    __builtin_prefetch(&next_obs_[s * static_cast<size_t>(obs_dim_)]);
    __builtin_prefetch(&action_[s * static_cast<size_t>(action_dim_)]);
    __builtin_prefetch(&hot_[s]);
  }

  // Appends slot's row to a checkpoint block.
  void AppendToBlock(int64_t slot, TransitionBlock* block) const;

  uint64_t item_id(int64_t slot) const { return hot_[static_cast<size_t>(slot)].item_id; }
  const float* obs(int64_t slot) const { return &obs_[Index(slot, obs_dim_)]; }
  const float* action(int64_t slot) const { return &action_[Index(slot, action_dim_)]; }
  float reward(int64_t slot) const { return hot_[static_cast<size_t>(slot)].reward; }
  const float* next_obs(int64_t slot) const { return &next_obs_[Index(slot, obs_dim_)]; }
  bool terminal(int64_t slot) const { return hot_[static_cast<size_t>(slot)].terminal != 0; }
  bool truncated(int64_t slot) const { return hot_[static_cast<size_t>(slot)].truncated != 0; }
  uint32_t actor_id(int64_t slot) const { return actor_id_[static_cast<size_t>(slot)]; }
  uint64_t episode_id(int64_t slot) const { return episode_id_[static_cast<size_t>(slot)]; }
  uint64_t policy_version(int64_t slot) const {
    return hot_[static_cast<size_t>(slot)].policy_version;
  }

 private:
  static size_t Index(int64_t slot, int dim) {
    return static_cast<size_t>(slot) * static_cast<size_t>(dim);
  }

  // The scalars a batch copies, one cache line-aligned record per row.
  struct alignas(32) HotRow {
    uint64_t item_id = 0;
    uint64_t policy_version = 0;
    float reward = 0.0f;
    uint8_t terminal = 0;
    uint8_t truncated = 0;
  };

  const int obs_dim_;
  const int action_dim_;
  std::vector<float> obs_;       // rows * obs_dim
  std::vector<float> action_;    // rows * action_dim
  std::vector<float> next_obs_;  // rows * obs_dim
  std::vector<HotRow> hot_;      // rows
  std::vector<uint32_t> actor_id_;    // rows (checkpoints only)
  std::vector<uint64_t> episode_id_;  // rows (checkpoints only)
};

// A RowSource over a checkpoint block. REQUIRES: the block's array lengths were
// checked against its size and the dims (CheckBlock in checkpoint.cc).
RowSource RowSourceFromBlock(const TransitionBlock& block);

}  // namespace col::replay
