// libFuzzer target: a WeightSnapshot from the wire becoming an actor's policy
// (actors/network_policy.h NetworkPolicy::LoadWeights, learner/nn/policy.h), as
// col-actor does with every col/weights sample. The input is the snapshot's
// protobuf body, parsed as the DDS reader does (idl/dds/wire.h DecodePayload,
// unknown fields rejected). It is loaded twice: into a fresh policy (the first
// snapshot builds the network) and into one already holding the lander's
// 8-16-16-2 actor (a newer snapshot replaces the weights). A policy that took
// the snapshot acts on a lander observation (8 values, 2 actions), as the actor would.
#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "actors/network_policy.h"
#include "idl/dds/topics.h"
#include "idl/dds/wire.h"
#include "learner/nn/mlp.h"
#include "learner/nn/snapshot.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

// A valid snapshot of an 8-16-16-2 actor with small weights.
col::WeightSnapshot LanderSnapshot() {
  col::learner::nn::MlpSpec spec;
  spec.input_dim = 8;
  spec.hidden = {16, 16};
  spec.output_dim = 2;
  spec.output_activation = col::learner::nn::Activation::kTanh;
  col::learner::nn::Mlp mlp(spec);
  std::mt19937_64 rng(1);
  mlp.Initialize(rng);
  col::WeightSnapshot s = col::learner::nn::ToSnapshot(mlp, "actor");
  s.set_obs_dim(8);
  s.set_action_dim(2);
  return s;
}

void Act(col::actors::NetworkPolicy& policy, int obs_dim, int action_dim, float fill) {
  std::vector<float> obs(static_cast<size_t>(obs_dim), fill);
  std::vector<float> action(static_cast<size_t>(action_dim));
  policy.Act(obs, action);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  col::fuzz::QuietLogging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> payload(col::dds::kWireHeaderBytes + size);
  const std::string body(reinterpret_cast<const char*>(data), size);
  col::dds::EncodeRawPayload(body, static_cast<uint32_t>(size), payload.data(), payload.size());
  col::dds::DecodeOptions options;
  options.max_body_bytes = col::dds::kWeights.spec.qos.max_payload_bytes;
  col::WeightSnapshot snapshot;
  if (col::dds::DecodePayload(payload.data(), payload.size(), options, &snapshot) !=
      col::dds::RejectReason::kNone) {
    return 0;
  }

  col::actors::NetworkPolicy fresh;
  // An actor acts with its environment's shapes, whatever the snapshot said.
  if (fresh.LoadWeights(snapshot).ok()) Act(fresh, 8, 2, 1.0f);

  static const col::WeightSnapshot lander = LanderSnapshot();
  col::actors::NetworkPolicy loaded;
  if (!loaded.LoadWeights(lander).ok()) std::abort();
  (void)loaded.LoadWeights(snapshot);
  Act(loaded, 8, 2, -1.0f);
  return 0;
}
