// Steps per second of quadrotor-landing, alone and flown by its scripted pilot.
// Run: build/release/tests/envsim/envsim_bench --benchmark_filter=Quadrotor
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <vector>

#include "envsim/quadrotor.h"
#include "envsim/quadrotor_expert.h"

namespace col::envsim {
namespace {

// Random actions from a precomputed table, resetting when an episode ends.
void BM_QuadrotorStep(benchmark::State& state) {
  QuadrotorLanding env;
  std::vector<std::array<float, kQuadrotorActionDim>> actions(4096);
  uint64_t x = 1;
  for (auto& a : actions) {
    for (float& v : a) {
      x = x * 6364136223846793005ULL + 1442695040888963407ULL;
      v = static_cast<float>((x >> 40) * 0x1.0p-24 * 2.0 - 1.0);
    }
  }
  std::array<float, kQuadrotorObsDim> obs{};
  uint64_t seed = 0;
  env.Reset(seed, obs);
  size_t i = 0;
  for (auto _ : state) {
    const StepResult r = env.Step(actions[i++ & 4095], obs);
    benchmark::DoNotOptimize(obs.data());
    if (r.terminated || r.truncated) env.Reset(++seed, obs);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_QuadrotorStep);

// One environment step plus one pilot action per iteration.
void BM_QuadrotorExpertStep(benchmark::State& state) {
  QuadrotorLanding env;
  std::unique_ptr<Expert> expert = MakeQuadrotorExpert();
  std::array<float, kQuadrotorObsDim> obs{};
  std::array<float, kQuadrotorActionDim> action{};
  uint64_t seed = 0;
  env.Reset(seed, obs);
  expert->Reset(seed);
  for (auto _ : state) {
    expert->Act(obs, action);
    const StepResult r = env.Step(action, obs);
    benchmark::DoNotOptimize(obs.data());
    if (r.terminated || r.truncated) {
      env.Reset(++seed, obs);
      expert->Reset(seed);
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_QuadrotorExpertStep);

}  // namespace
}  // namespace col::envsim
