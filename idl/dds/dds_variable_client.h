// DdsVariableClient: the VariableClient of a distributed actor, the newest
// WeightSnapshot on col/weights (durable: a late-joining actor gets the current
// policy at once). Not thread-safe: one owner (the actor's stepping thread).
#pragma once

#include <memory>
#include <optional>

#include "idl/core/variable_client.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"

namespace col::dds {

class DdsVariableClient : public VariableClient {
 public:
  // `participant` outlives the client.
  static Result<std::unique_ptr<DdsVariableClient>> Create(Participant& participant);

  // The newest snapshot taken, if its version is above every one returned before.
  Result<std::optional<WeightSnapshot>> Poll() override;
  uint64_t newest_version() const override { return newest_version_; }
  // A learner publishes the snapshots (a writer is matched).
  bool connected() const { return weights_->matched_writers() > 0; }

 private:
  explicit DdsVariableClient(Reader<WeightSnapshot> reader) : weights_(std::move(reader)) {}
  std::optional<Reader<WeightSnapshot>> weights_;
  uint64_t newest_version_ = 0;
  std::optional<uint64_t> returned_;  // version of the last snapshot Poll returned
};

}  // namespace col::dds
