// Adam (Kingma & Ba) over the parameters of one Mlp, with its own learning
// rate. Not thread-safe: one owner, which also owns the network it steps.
#pragma once

#include <cstdint>

#include "learner/nn/mlp.h"

namespace col::learner::nn {

struct AdamConfig {
  float learning_rate = 1e-3f;  // per network (actor 1e-3, critic 1e-4 in CoL)
  float beta1 = 0.9f;           // first-moment decay
  float beta2 = 0.999f;         // second-moment decay
  float epsilon = 1e-8f;        // added to the bias-corrected sqrt(v)
};

class Adam {
 public:
  Adam(AdamConfig config, const MlpSpec& spec);

  // One step: t += 1; m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2;
  // theta -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps).
  // REQUIRES: grads and net shaped like the spec given at construction.
  void Step(const MlpParams& grads, Mlp* net);

  const AdamConfig& config() const { return config_; }
  uint64_t t() const { return t_; }
  const MlpParams& m() const { return m_; }
  const MlpParams& v() const { return v_; }
  // For checkpoint restore.
  void Restore(uint64_t t, MlpParams m, MlpParams v);

 private:
  AdamConfig config_;
  uint64_t t_ = 0;
  MlpParams m_;
  MlpParams v_;
};

}  // namespace col::learner::nn
