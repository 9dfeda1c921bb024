// Conversion between networks (and same-shaped parameter sets such as Adam
// moments) and the WeightSnapshot / Tensor protos. Tensors are named
// "<net>/<layer>/w" (shape [out, in], row-major) and "<net>/<layer>/b" ([out]).
// Free functions on values: thread-safe for distinct arguments.
#pragma once

#include <string_view>

#include "idl/base/status.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/weights.pb.h"
#include "learner/nn/adam.h"
#include "learner/nn/mlp.h"

namespace col::learner::nn {

// Appends every layer of `params` as tensors named after `net`.
void AppendTensors(const MlpParams& params, std::string_view net,
                   google::protobuf::RepeatedPtrField<Tensor>* tensors);

// Reads the tensors of `net` into `params`, which must already have the
// expected shapes (MlpParams::Zeros). A missing tensor or a shape mismatch is an
// InvalidArgument error naming the tensor.
Status ReadTensors(const google::protobuf::RepeatedPtrField<Tensor>& tensors, std::string_view net,
                   MlpParams* params);

// A snapshot of one network: its tensors and spec().Architecture(). obs_dim and
// action_dim are the caller's to set.
WeightSnapshot ToSnapshot(const Mlp& mlp, std::string_view net);

// Loads `net`'s tensors into `mlp`. Refuses (FailedPrecondition) a snapshot whose
// architecture string differs from mlp->spec().Architecture(); mlp is unchanged
// on error.
Status FromSnapshot(const WeightSnapshot& snapshot, std::string_view net, Mlp* mlp);

// Adam's step count and moments, tensors named after `net`.
void SaveAdam(const Adam& adam, std::string_view net, AdamState* out);
// Restores what SaveAdam wrote into an Adam for `spec`; InvalidArgument names
// the missing or misshapen tensor, and `adam` is unchanged then.
Status LoadAdam(const AdamState& in, std::string_view net, const MlpSpec& spec, Adam* adam);

// The count a learner checkpoint keeps under `name` in its counters (doubles on
// the wire): 0 when absent; DataLoss naming it when the value is not a whole
// number within [0, 2^53] (a damaged or forged file: casting it would be UB).
Result<uint64_t> ReadCounter(const LearnerCheckpoint& checkpoint, std::string_view name);

}  // namespace col::learner::nn
