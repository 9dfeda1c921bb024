// Configuration of DAPG (Rajeswaran et al., "Learning Complex Dexterous
// Manipulation with Deep RL and Demonstrations"), the paper's policy-gradient
// baseline: defaults from the authors' mjrl / hand_dapg code as
// ../shared/notes/col-facts.md records them. The TOML keys are the field names
// with a "dapg_" prefix. A plain value: thread-safe to read concurrently.
#pragma once

#include <cstdint>
#include <vector>

#include "idl/base/status.h"

namespace col::learner {

struct DapgConfig {
  // Gaussian policy: an MLP mean (tanh hidden layers, linear output) and a
  // state-independent log standard deviation per action dim.
  std::vector<int> policy_hidden{32, 32};  // hidden widths of the mean network
  float init_log_std = 0.0f;               // log std at initialisation
  float min_log_std = -3.0f;               // floor of the log std after every step

  // Sampling and the natural policy gradient.
  int trajectories_per_iteration = 200;  // N complete episodes per NPG iteration
  double delta = 0.05;                   // normalized step size: alpha = sqrt(delta / g'F^-1 g)
  int cg_iterations = 10;                // conjugate-gradient iterations for F^-1 g
  double cg_damping = 1e-4;              // added to F in CG: (F + damping I) x = g

  // Advantages: GAE over the value baseline, whitened.
  double gamma = 0.995;      // discount of returns and TD residuals
  double gae_lambda = 0.97;  // GAE lambda

  // Demonstrations: each demonstration pair gets the pseudo-advantage
  // lambda0 * lambda1^k at iteration k (0 for lambda0 = 0: plain NPG).
  double lambda0 = 0.01;  // initial demonstration weight, relative to whitened advantages
  double lambda1 = 0.95;  // its decay per iteration

  // Behaviour-cloning pre-training of the mean on the demonstrations (MSE):
  // bc_epochs x (demo transitions / bc_batch_size) Adam steps on random minibatches.
  int bc_epochs = 5;       // 0: no pre-training
  int bc_batch_size = 32;  // transitions per BC step
  float bc_lr = 1e-3f;     // Adam learning rate of BC

  // Value baseline: an MLP on clip(obs, +-10) / 10 and (t / 1000)^1..4, fitted
  // to the discounted returns after every policy step.
  std::vector<int> baseline_hidden{128, 128};  // hidden widths (ReLU, linear output)
  float baseline_lr = 1e-3f;                   // Adam learning rate
  int baseline_epochs = 2;                     // passes over the iteration's samples per fit
  int baseline_batch_size = 64;                // transitions per Adam step

  uint64_t seed = 0;  // network initialisation and minibatch draws (set from the run's seed)
};

// Checks ranges; the error names the field by its TOML key ("dapg_delta: ...").
Status ValidateDapgConfig(const DapgConfig& config);

}  // namespace col::learner
