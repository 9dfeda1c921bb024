// Selector: the strategy that chooses which stored items make up a batch
// (Reverb's selectors). A ReplayTable owns one and calls it under its lock;
// selectors are not thread-safe: one owner.
//
// Items are addressed by (buffer, slot): slots of the expert buffer only grow;
// an agent slot is reused when the FIFO ring evicts its item, which the
// selector learns from Inserted for the same slot.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

#include "idl/base/status.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/replay.pb.h"

namespace col::replay {

// The random engine every selector draws from (seeded by the table, checkpointed).
using Rng = std::mt19937_64;

// A uniform index in [0, n) from one engine draw (Lemire's multiply-shift; the
// bias, at most n / 2^64, is far below sampling error). REQUIRES: n > 0.
__extension__ typedef unsigned __int128 Uint128;  // GCC/Clang builtin
inline int64_t UniformIndex(Rng& rng, int64_t n) {
  return static_cast<int64_t>((static_cast<Uint128>(rng()) * static_cast<uint64_t>(n)) >> 64);
}

// Items stored when a batch is selected.
struct BufferSizes {
  int64_t expert = 0;
  int64_t agent = 0;
};

// One chosen row.
struct Selection {
  BufferKind buffer = BUFFER_UNSPECIFIED;
  int64_t slot = 0;
  float probability = 0.0f;  // probability of drawing this item in one draw
  float weight = 1.0f;       // importance weight (1 for non-prioritized selectors)
};

// An item the table holds, for SaveState and the restore path.
struct ItemRef {
  BufferKind buffer = BUFFER_UNSPECIFIED;
  int64_t slot = 0;
  uint64_t item_id = 0;
};

class Selector {
 public:
  virtual ~Selector() = default;

  // "fixed_ratio", "uniform", "prioritized" or "queue".
  virtual std::string_view name() const = 0;

  // A new item sits at (buffer, slot); for the agent buffer it replaces the
  // item that was there.
  virtual void Inserted(BufferKind buffer, int64_t slot, uint64_t item_id) = 0;

  // Ok when a batch of `batch_size` can be selected now; otherwise
  // FailedPrecondition saying what is missing (the table waits on it).
  virtual Status CheckReady(int batch_size, bool expert_only, const BufferSizes& sizes) const = 0;

  // Chooses `batch_size` rows into `out` (resized). expert_only draws from the
  // expert buffer alone (pre-training). REQUIRES: CheckReady is ok.
  virtual void Select(int batch_size, bool expert_only, const BufferSizes& sizes, Rng& rng,
                      std::vector<Selection>* out) = 0;

  // A learner's new priority for a stored item; ignored by non-prioritized
  // selectors. REQUIRES: priority finite and >= 0 (the table validates).
  virtual void UpdatePriority(BufferKind buffer, int64_t slot, float priority) {
    (void)buffer, (void)slot, (void)priority;
  }

  // Selector state for a checkpoint, `items` being every stored item in buffer
  // order (expert, then agent oldest first). Stateless selectors write nothing.
  virtual void SaveState(const std::vector<ItemRef>& items, PrioritySelectorState* state) const {
    (void)items, (void)state;
  }
  // Applies checkpointed state after the restored items were Inserted; `items`
  // as in SaveState for the restored table.
  virtual void RestoreState(const std::vector<ItemRef>& items, const PrioritySelectorState& state) {
    (void)items, (void)state;
  }
};

}  // namespace col::replay
