// The policy an actor acts with. Implementations wrap a learner network
// (learner/) or a scripted expert; the actor side only sees this interface.
// A Policy is not thread-safe: one owner (the actor's stepping thread).
#pragma once

#include <cstdint>
#include <span>

#include "idl/base/status.h"
#include "idl/proto/weights.pb.h"

namespace col {

class Policy {
 public:
  virtual ~Policy() = default;

  // Writes the deterministic action for one observation.
  // REQUIRES: sizes match the environment spec the policy was built for.
  virtual void Act(std::span<const float> obs, std::span<float> action) = 0;

  // Swaps in new weights (between steps, never mid-step). InvalidArgument when the
  // snapshot's architecture or shapes do not fit; the old weights stay in use.
  virtual Status LoadWeights(const WeightSnapshot& snapshot) = 0;

  // Version of the weights in use (0 until the first LoadWeights, or the initial weights).
  virtual uint64_t version() const = 0;
};

}  // namespace col
