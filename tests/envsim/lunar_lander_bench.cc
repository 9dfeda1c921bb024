// Environment step throughput on one core: single env and EnvironmentBatch, with
// random-looking actions (a fixed cycle) and with the heuristic in the loop.
#include <benchmark/benchmark.h>

#include <vector>

#include "envsim/environment_batch.h"
#include "envsim/gym_rng.h"
#include "envsim/lunar_lander.h"
#include "envsim/lunar_lander_expert.h"

namespace col::envsim {
namespace {

void BM_LunarLanderStepConstantCycle(benchmark::State& state) {
  LunarLander env;
  std::vector<float> obs(8);
  uint64_t seed = 0;
  env.Reset(seed, obs);
  int t = 0;
  for (auto _ : state) {
    // A cycle that fires both engines part of the time, like random actions.
    const float action[2] = {(t % 7) / 3.5f - 1.0f, (t % 5) / 2.0f - 1.0f};
    ++t;
    const StepResult r = env.Step(action, obs);
    if (r.terminated || r.truncated) env.Reset(++seed, obs);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LunarLanderStepConstantCycle);

void BM_LunarLanderStepHeuristic(benchmark::State& state) {
  LunarLander env;
  std::vector<float> obs(8);
  float action[2];
  uint64_t seed = 0;
  env.Reset(seed, obs);
  for (auto _ : state) {
    LunarLanderHeuristic(obs, action);
    const StepResult r = env.Step(action, obs);
    if (r.terminated || r.truncated) env.Reset(++seed, obs);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LunarLanderStepHeuristic);

void BM_LunarLanderReset(benchmark::State& state) {
  LunarLander env;
  std::vector<float> obs(8);
  uint64_t seed = 0;
  for (auto _ : state) env.Reset(seed++, obs);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LunarLanderReset);

// K landers in an EnvironmentBatch with uniform random actions (drawn before
// timing); items are env steps, so the figure compares with the single env.
void BM_LunarLanderBatchRandom(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  auto batch = EnvironmentBatch::Make(kLunarLanderName, {.num_envs = k, .first_seed = 0});
  if (!batch.ok()) {
    state.SkipWithError(batch.status().ToString().c_str());
    return;
  }
  constexpr int kRows = 1024;
  NumpyRandomState rng = NumpyRandomState::FromLegacySeed(0);
  std::vector<float> actions(static_cast<size_t>(kRows) * k * 2);
  for (float& a : actions) a = static_cast<float>(rng.Uniform(-1.0, 1.0));
  const size_t row = static_cast<size_t>(k) * 2;
  int64_t t = 0;
  for (auto _ : state) {
    (*batch)->Step(std::span<const float>(actions).subspan((t++ % kRows) * row, row));
  }
  state.SetItemsProcessed(state.iterations() * k);
}
BENCHMARK(BM_LunarLanderBatchRandom)->Arg(1)->Arg(8)->Arg(32);

}  // namespace
}  // namespace col::envsim
