// A deterministic policy network for actors: built from a WeightSnapshot,
// evaluated one observation at a time without allocating. Not thread-safe (it
// owns its scratch buffer): one per actor thread.
#pragma once

#include <cstdlib>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "idl/base/status.h"
#include "idl/proto/weights.pb.h"

namespace col::learner::nn {

class Mlp;

class PolicyNetwork {
 public:
  // Builds the network that `snapshot` describes (its architecture string must
  // be an actor MLP without side input: "mlp 8-128-128-128-2 elu tanh") and
  // loads the tensors named "<net>/<layer>/{w,b}".
  static Result<std::unique_ptr<PolicyNetwork>> FromSnapshot(const WeightSnapshot& snapshot,
                                                             std::string_view net = "actor");
  ~PolicyNetwork();
  PolicyNetwork(const PolicyNetwork&) = delete;
  PolicyNetwork& operator=(const PolicyNetwork&) = delete;

  // Replaces the weights with a newer snapshot of the same architecture
  // (FailedPrecondition otherwise; the old weights stay on error).
  Status Load(const WeightSnapshot& snapshot);

  // action = pi(clip(obs)), clipped by the snapshot's obs_clip as the learner
  // clipped its batches. REQUIRES: obs.size() == obs_dim(), action.size() == action_dim().
  void Act(std::span<const float> obs, std::span<float> action);

  int obs_dim() const;
  int action_dim() const;
  const std::string& architecture() const { return architecture_; }
  // exp(action_log_std) of the snapshot (a Gaussian policy's std per action
  // dim); empty for a deterministic policy.
  std::span<const float> action_std() const { return action_std_; }

 private:
  PolicyNetwork(std::unique_ptr<Mlp> mlp, std::string net);

  std::unique_ptr<Mlp> mlp_;
  std::string net_;
  std::string architecture_;
  float obs_clip_ = 0.0f;  // > 0: inputs clipped to [-obs_clip_, obs_clip_]
  std::vector<float> action_std_;
  struct FreeDeleter {
    void operator()(float* p) const { std::free(p); }
  };
  std::unique_ptr<float, FreeDeleter> scratch_;  // 64-byte aligned: ScratchSize() + obs_dim floats
};

// Clips every observation value to [-clip, clip] in place: the one input
// preprocessing of acting (PolicyNetwork::Act) and of training (CoLLearner,
// per batch). REQUIRES: clip > 0.
void ClipObservations(std::span<float> obs, float clip);

// Parses an architecture string produced by MlpSpec::Architecture().
struct MlpSpec;
Result<MlpSpec> ParseArchitecture(std::string_view architecture);

}  // namespace col::learner::nn
