#include "learner/tools/bench_update.h"

#include <chrono>
#include <ctime>
#include <memory>
#include <random>

#include "learner/col/col_learner.h"

namespace col::learner {

Batch SyntheticBatch(int n, int obs_dim, int action_dim, int n_expert, float terminal_fraction,
                     uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal;
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Batch b;
  b.size = n;
  b.obs_dim = obs_dim;
  b.action_dim = action_dim;
  for (int i = 0; i < n * obs_dim; ++i) {
    b.obs.push_back(normal(rng));
    b.next_obs.push_back(normal(rng));
  }
  for (int i = 0; i < n * action_dim; ++i) b.action.push_back(uniform(rng));
  for (int i = 0; i < n; ++i) {
    b.reward.push_back(normal(rng));
    b.terminal.push_back(unit(rng) < terminal_fraction ? 1 : 0);
    b.truncated.push_back(0);
    b.item_id.push_back(static_cast<uint64_t>(i));
    b.buffer.push_back(i < n_expert ? BUFFER_EXPERT : BUFFER_AGENT);
    b.probability.push_back(1.0f / static_cast<float>(n));
    b.weight.push_back(1.0f);
  }
  return b;
}

Result<BenchUpdateResult> RunBenchUpdate(const BenchUpdateOptions& o) {
  if (o.batch <= 0 || o.hidden <= 0 || o.layers <= 0 || o.updates <= 0 || o.warmup < 0) {
    return InvalidArgument("bench-update: batch, hidden, layers and updates must be > 0");
  }
  CoLConfig config;
  config.variant = "bench";
  config.batch_size = o.batch;
  config.actor_hidden.assign(static_cast<size_t>(o.layers), o.hidden);
  config.critic_hidden = config.actor_hidden;
  config.critic_action_join = CriticActionJoin::kInput;
  config.tau = 0.005f;
  config.threads = o.threads;
  COL_ASSIGN_OR_RETURN(std::unique_ptr<CoLLearner> learner,
                       CoLLearner::Create(config, o.obs_dim, o.action_dim));

  const Batch b = SyntheticBatch(o.batch, o.obs_dim, o.action_dim, o.batch / 4, 0.01f, /*seed=*/0);

  UpdateStats stats;
  for (int i = 0; i < o.warmup; ++i) COL_RETURN_IF_ERROR(learner->Update(b, Phase::kTrain, &stats));
  const std::clock_t cpu_start = std::clock();
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < o.updates; ++i)
    COL_RETURN_IF_ERROR(learner->Update(b, Phase::kTrain, &stats));
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  BenchUpdateResult r;
  r.seconds = elapsed.count();
  r.cpu_updates_per_s = o.updates / cpu_seconds;
  r.updates_per_s = o.updates / r.seconds;
  return r;
}

}  // namespace col::learner
