// Finiteness checks of what the learner publishes and saves: a NaN or infinity
// in a network is never put on the wire, loaded by an actor, or written over a
// good checkpoint. Free functions on values: thread-safe for distinct arguments.
#pragma once

#include "idl/base/status.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/weights.pb.h"

namespace col::learner::nn {

// Ok when every value of `snapshot` (tensors, action_log_std, obs_clip) is
// finite; InvalidArgument naming the first tensor and index that is not.
Status CheckFinite(const WeightSnapshot& snapshot);

// Ok when the networks, target networks and Adam moments of `checkpoint` are
// all finite; InvalidArgument naming the first one that is not.
Status CheckFinite(const LearnerCheckpoint& checkpoint);

}  // namespace col::learner::nn
