// bench-update: times CoLLearner::Update on a synthetic batch with the same
// networks, batch composition and thread count as the PyTorch peer
// (shared/peers/torch_col_update.py). Runs on the calling thread.
#pragma once

#include <cstdint>

#include "idl/base/status.h"
#include "idl/core/batch.h"

namespace col::learner {

struct BenchUpdateOptions {
  int batch = 512;     // transitions per update
  int hidden = 128;    // width of every hidden layer
  int layers = 3;      // hidden layers of actor and critic
  int obs_dim = 8;     // LunarLanderContinuous observation
  int action_dim = 2;  // LunarLanderContinuous action
  int threads = 1;     // Eigen threads
  int updates = 2000;  // timed updates
  int warmup = 100;    // untimed updates first
};

struct BenchUpdateResult {
  double updates_per_s = 0;      // timed updates / wall-clock seconds
  double seconds = 0;            // wall-clock seconds of the timed updates
  double cpu_updates_per_s = 0;  // timed updates / process CPU seconds (less sensitive to load)
};

// A batch of n rows, the first n_expert from the expert buffer: Gaussian
// observations and rewards, uniform actions in [-1, 1], a terminal_fraction of
// terminal rows, unit importance weights. Deterministic per seed.
Batch SyntheticBatch(int n, int obs_dim, int action_dim, int n_expert, float terminal_fraction,
                     uint64_t seed);

// The peer's setting: critic action joined at the input, tau 0.005, 25% expert
// rows, 1% terminal rows, Gaussian observations and rewards, uniform actions.
Result<BenchUpdateResult> RunBenchUpdate(const BenchUpdateOptions& options);

}  // namespace col::learner
