// TrainConfig: the one config of a run, the same keys in col-train, col-learner
// and col-launch (which translates it into every child's flags): the algorithm,
// the schedule, the replay, the actors' noise, evaluation and logging. A plain
// value: not thread-safe to mutate concurrently.
#pragma once

#include <cstdint>
#include <string>

#include "idl/base/status.h"
#include "learner/col/config.h"
#include "learner/dapg/config.h"

namespace col::learner {

struct TrainConfig {
  std::string env = "lunar-lander-continuous";  // registry name or gym id
  std::string demos;           // demonstration file; required when the variant uses demonstrations
  std::string out;             // run folder: config, metrics.csv, episodes.csv, checkpoints/
  uint64_t seed = 0;           // seeds networks, replay sampling, episode seeds and noise
  int64_t env_steps = 300000;  // environment steps of the RL phase
  bool resume = false;         // continue from out/checkpoints if present

  // Actors.
  int num_envs = 1;  // environments stepped together
  // "gaussian", "ou" (Ornstein-Uhlenbeck), "none", or "policy" (DAPG: the
  // policy's own Gaussian; the default, and the only choice, for variant dapg).
  std::string noise = "gaussian";
  float noise_sigma = 0.25f;      // std of Gaussian noise / OU sigma
  float ou_theta = 0.15f;         // OU mean reversion
  int env_steps_per_cycle = 100;  // env steps between blocks of updates (authors' code: 100)

  // Replay.
  std::string selector;             // "" = from the variant: fixed_ratio, uniform or prioritized
  int64_t agent_capacity = 500000;  // agent FIFO capacity
  int64_t min_replay_size = 1000;   // agent transitions before the first RL update
  float per_alpha = 0.3f;           // PER priority exponent
  float per_beta = 1.0f;            // PER importance-weight exponent
  float per_epsilon = 1e-6f;        // the selector adds it to |TD error| for the priority (once)

  // Evaluation and logging.
  int64_t eval_every = 5000;         // env steps between evaluations (and one after pre-training)
  int eval_episodes = 10;            // deterministic episodes per evaluation
  uint64_t eval_seed = 1000000;      // first evaluation seed (seeds eval_seed .. +eval_episodes-1)
  int64_t log_every = 1000;          // env steps (pre-training: updates) between metrics rows
  int64_t checkpoint_every = 50000;  // env steps between checkpoints (0 = only at the end)
  double progress_seconds = 2.0;     // period of the progress line

  CoLConfig learner;  // the algorithm (variant, losses, networks, schedule)
  DapgConfig dapg;    // DAPG's settings, used when learner.variant is "dapg"
};

// The variant is DAPG (learner/dapg), trained on-policy; otherwise CoL's family.
bool IsDapg(const TrainConfig& config);
// Whether the run needs a demonstration file: CoL variants that pre-train or
// mix in expert samples, DAPG when it pre-trains or augments its gradient.
bool UsesDemonstrations(const TrainConfig& config);

// The replay selector a config trains with: `selector` when set, else
// "queue" for DAPG (every transition once, in order), "prioritized" for PER
// variants, "fixed_ratio" when batches mix in demonstrations, "uniform" otherwise.
std::string ReplaySelectorFor(const TrainConfig& config);

// Checks the whole config before any work starts; the error names the field.
// The noise fields are checked for range here; the actors check their own
// constraints again (actors::ValidateNoiseConfig) when they start.
Status ValidateTrainConfig(const TrainConfig& config);

}  // namespace col::learner
