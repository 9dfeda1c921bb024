// K environments of one kind stepped together for an actor: observations and
// actions live in contiguous row-major arrays (K x obs_dim, K x action_dim), and an
// environment whose episode ends is reset at once with the next seed of the
// batch's seed stream. Not thread-safe: one owner.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "envsim/environment.h"

namespace col::envsim {

struct EnvironmentBatchConfig {
  int num_envs = 1;         // K, the number of environments stepped together
  uint64_t first_seed = 0;  // episodes take seeds first_seed, first_seed + 1, ... in start order
};

// What one environment of the batch did in the latest Step.
struct BatchStepInfo {
  StepResult step;              // reward, terminated/truncated and end reason of the step
  uint64_t episode_seed = 0;    // seed of the episode the step belonged to
  int episode_length = 0;       // steps of that episode so far (including this one)
  double episode_return = 0.0;  // sum of that episode's rewards so far
  bool reset = false;           // the episode ended and the env was reset with a new seed
};

class EnvironmentBatch {
 public:
  // Makes `config.num_envs` environments by registry name. InvalidArgument when
  // num_envs < 1; NotFound for an unknown name.
  static Result<std::unique_ptr<EnvironmentBatch>> Make(const std::string& env_name,
                                                        const EnvironmentBatchConfig& config);

  // REQUIRES: !envs.empty(), all with the same spec.
  EnvironmentBatch(std::vector<std::unique_ptr<Environment>> envs, uint64_t first_seed);
  EnvironmentBatch(const EnvironmentBatch&) = delete;
  EnvironmentBatch& operator=(const EnvironmentBatch&) = delete;

  const EnvironmentSpec& spec() const { return spec_; }
  int size() const { return static_cast<int>(envs_.size()); }

  // Current observations (K x obs_dim): after an auto-reset, the new episode's first.
  std::span<const float> obs() const { return obs_; }
  std::span<const float> obs(int i) const;
  // What the latest Step produced (K x obs_dim): for an env that was reset, the
  // last observation of the episode that ended (the next_obs of its transition).
  std::span<const float> next_obs() const { return next_obs_; }
  std::span<const float> next_obs(int i) const;
  // Per-env results of the latest Step.
  std::span<const BatchStepInfo> infos() const { return infos_; }
  // Seed of each env's current episode.
  uint64_t episode_seed(int i) const { return seeds_[i]; }
  // The seed the next episode to start will get.
  uint64_t next_seed() const { return next_seed_; }

  // Steps every env with its row of `actions` (K x action_dim) and auto-resets
  // those whose episode ended. REQUIRES: actions.size() == K * action_dim.
  void Step(std::span<const float> actions);

 private:
  void StartEpisode(int i);

  std::vector<std::unique_ptr<Environment>> envs_;
  EnvironmentSpec spec_;
  uint64_t next_seed_;
  std::vector<float> obs_, next_obs_;
  std::vector<BatchStepInfo> infos_;
  std::vector<uint64_t> seeds_;
  std::vector<int> lengths_;
  std::vector<double> returns_;
};

}  // namespace col::envsim
