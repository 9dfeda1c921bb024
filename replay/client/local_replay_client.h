// LocalReplayClient: the ReplayClient of a single-process run (col-train), a
// ReplayTable in the same process behind the same interface the DDS client
// implements. Not thread-safe: one owner (the table itself is thread-safe).
#pragma once

#include "idl/core/replay_client.h"
#include "replay/table.h"

namespace col::replay {

class LocalReplayClient : public ReplayClient {
 public:
  // `table` outlives the client.
  explicit LocalReplayClient(ReplayTable* table) : table_(table) {}

  Status Insert(const TransitionChunk& chunk) override { return table_->InsertChunk(chunk); }
  // The table's DeadlineExceeded (rate limiter, or a buffer not yet filled) is Ok(false).
  Result<bool> Sample(const SampleSpec& spec, Batch* out) override;
  Status UpdatePriorities(std::span<const uint64_t> item_ids,
                          std::span<const float> abs_td_errors) override {
    return table_->UpdatePriorities(item_ids, abs_td_errors);
  }
  uint64_t inserts_total() const override { return table_->Stats().inserts_total(); }

 private:
  ReplayTable* table_;
};

}  // namespace col::replay
