// Environment step throughput on one core: single env and EnvironmentBatch, with
// random-looking actions (a fixed cycle) and with the heuristic in the loop.
#include <benchmark/benchmark.h>

#include <vector>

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

}  // namespace
}  // namespace col::envsim
