// TransitionStorage: the rows the expert and agent buffers keep, addressed by
// slot. What a batch copies of a row - the scalars (item id, policy version,
// reward, flags), obs, next_obs and action - sits in one record whose stride is
// a multiple of the 64-byte cache line (128 bytes for the lander: two lines), so
// a random row costs two cache misses rather than one per array (batch gathers
// are memory bound). Actor and episode ids, needed only by checkpoints, are kept
// in their own arrays. Not thread-safe: one owner (a buffer, inside a
// ReplayTable's lock).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "idl/core/batch.h"
#include "idl/proto/checkpoint.pb.h"

namespace col::replay {

// Rows to copy in, as pointers into a validated TransitionChunk, DemoEpisode or
// TransitionBlock. Per-row arrays that are null take the scalar beside them.
struct RowSource {
  int64_t num_rows = 0;
  const float* obs = nullptr;                 // num_rows * obs_dim
  const float* action = nullptr;              // num_rows * action_dim
  const float* reward = nullptr;              // num_rows
  const float* next_obs = nullptr;            // num_rows * obs_dim
  const bool* terminal = nullptr;             // num_rows
  const bool* truncated = nullptr;            // num_rows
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
  int64_t rows() const { return rows_; }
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
    const std::byte* r = Record(slot);
    for (size_t off = 0; off < stride_; off += kLine) __builtin_prefetch(r + off);
  }

  // Appends slot's row to a checkpoint block.
  void AppendToBlock(int64_t slot, TransitionBlock* block) const;

  uint64_t item_id(int64_t slot) const { return Hot(slot).item_id; }
  const float* obs(int64_t slot) const { return Floats(slot, obs_offset_); }
  const float* action(int64_t slot) const { return Floats(slot, action_offset_); }
  float reward(int64_t slot) const { return Hot(slot).reward; }
  const float* next_obs(int64_t slot) const { return Floats(slot, next_obs_offset_); }
  bool terminal(int64_t slot) const { return Hot(slot).terminal != 0; }
  bool truncated(int64_t slot) const { return Hot(slot).truncated != 0; }
  uint32_t actor_id(int64_t slot) const { return actor_id_[static_cast<size_t>(slot)]; }
  uint64_t episode_id(int64_t slot) const { return episode_id_[static_cast<size_t>(slot)]; }
  uint64_t policy_version(int64_t slot) const { return Hot(slot).policy_version; }
  // Bytes per row record (a multiple of 64).
  size_t stride() const { return stride_; }

 private:
  static constexpr size_t kLine = 64;
  // The scalars a batch copies, at the start of each record.
  struct HotRow {
    uint64_t item_id = 0;
    uint64_t policy_version = 0;
    float reward = 0.0f;
    uint8_t terminal = 0;
    uint8_t truncated = 0;
  };
  // One cache line of record storage (the vector's elements, so records are aligned).
  struct alignas(kLine) Line {
    std::byte bytes[kLine];
  };

  // From the start of the lines' storage, not from a Line's member array: a record
  // spans several lines, and indexing past `bytes[kLine]` is out of bounds (clang's
  // UBSan, the fuzz build, reports it).
  std::byte* Record(int64_t slot) {
    return reinterpret_cast<std::byte*>(lines_.data()) + static_cast<size_t>(slot) * stride_;
  }
  const std::byte* Record(int64_t slot) const {
    return reinterpret_cast<const std::byte*>(lines_.data()) + static_cast<size_t>(slot) * stride_;
  }
  HotRow Hot(int64_t slot) const {
    HotRow h;
    std::memcpy(&h, Record(slot), sizeof(HotRow));
    return h;
  }
  // Floats at `offset` in slot's record (written there by memcpy in Write).
  const float* Floats(int64_t slot, size_t offset) const {
    return reinterpret_cast<const float*>(Record(slot) + offset);
  }

  const int obs_dim_;
  const int action_dim_;
  const size_t obs_offset_;  // bytes into a record
  const size_t next_obs_offset_;
  const size_t action_offset_;
  const size_t stride_;      // bytes per record, a multiple of kLine
  std::vector<Line> lines_;  // rows * stride_ / kLine
  int64_t rows_ = 0;
  std::vector<uint32_t> actor_id_;    // rows (checkpoints only)
  std::vector<uint64_t> episode_id_;  // rows (checkpoints only)
};

// A RowSource over a checkpoint block. REQUIRES: the block's array lengths were
// checked against its size and the dims (CheckBlock in checkpoint.cc).
RowSource RowSourceFromBlock(const TransitionBlock& block);

}  // namespace col::replay
