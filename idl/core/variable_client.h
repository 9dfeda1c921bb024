// VariableClient (Acme's name): where an actor gets the newest policy weights,
// with their version, from a learner in the same process (LocalVariableClient
// over a VariableSource) or over DDS (actors/dds_variable_client.h, col/weights).
// Implementations are not thread-safe: one owner (the actor's stepping thread).
#pragma once

#include <cstdint>
#include <optional>

#include "idl/base/status.h"
#include "idl/proto/weights.pb.h"

namespace col {

class VariableClient {
 public:
  virtual ~VariableClient() = default;

  // The newest snapshot if it is newer than the last one this call returned;
  // nullopt when there is nothing new. Never blocks.
  virtual Result<std::optional<WeightSnapshot>> Poll() = 0;

  // Newest version this client has seen, used or not (for the policy lag).
  virtual uint64_t newest_version() const = 0;
};

// What a learner offers an in-process actor: its current actor weights.
// Not thread-safe: called from the owner's thread only.
class VariableSource {
 public:
  virtual ~VariableSource() = default;
  // Changes whenever the weights change (col-train: the learner step).
  virtual uint64_t variables_version() const = 0;
  // The actor's weights now, with `version` = variables_version().
  virtual WeightSnapshot Variables() const = 0;
};

// The in-process VariableClient: pulls from a VariableSource in the same
// process when its version moved. Not thread-safe: one owner.
class LocalVariableClient : public VariableClient {
 public:
  // `source` outlives the client.
  explicit LocalVariableClient(const VariableSource* source) : source_(source) {}
  Result<std::optional<WeightSnapshot>> Poll() override;
  uint64_t newest_version() const override { return source_->variables_version(); }

 private:
  const VariableSource* source_;
  std::optional<uint64_t> returned_;  // version of the last snapshot Poll returned
};

}  // namespace col
