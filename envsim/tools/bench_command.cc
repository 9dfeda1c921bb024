// col-env bench: environment steps per CPU-second of this process (and per
// wall-clock second), stepping one environment or an EnvironmentBatch.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "envsim/environment_batch.h"
#include "envsim/gym_rng.h"
#include "envsim/tools/command.h"
#include "idl/base/main_runner.h"

namespace col::envsim {
namespace {

struct BenchOptions {
  std::string env = "lunar-lander-continuous";  // registry name
  int batch = 1;                                // envs stepped together (EnvironmentBatch if > 1)
  double seconds = 3.0;                         // how long to measure
};

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

Status RunBench(const BenchOptions& o) {
  if (o.batch < 1) return InvalidArgument("--batch " + std::to_string(o.batch) + " must be >= 1");
  if (!(o.seconds > 0)) return InvalidArgument("--seconds must be > 0");
  COL_ASSIGN_OR_RETURN(
      std::unique_ptr<EnvironmentBatch> batch,
      FlagValueError(EnvironmentBatch::Make(o.env, {.num_envs = o.batch, .first_seed = 0})));
  const EnvironmentSpec& spec = batch->spec();
  // Actions drawn before timing: uniform in the bounds, as the random reference policy.
  NumpyRandomState rng = NumpyRandomState::FromLegacySeed(0);
  constexpr int kActionRows = 4096;
  std::vector<float> actions(static_cast<size_t>(kActionRows) * o.batch * spec.action_dim);
  for (size_t i = 0; i < actions.size(); ++i) {
    const int d = static_cast<int>(i % spec.action_dim);
    actions[i] = static_cast<float>(rng.Uniform(spec.action_low[d], spec.action_high[d]));
  }
  const size_t row = static_cast<size_t>(o.batch) * spec.action_dim;
  int64_t steps = 0, episodes = 0;
  // The figure is per CPU-second of this process (one core), so other processes
  // sharing the machine do not dilute it; wall-clock throughput is printed too.
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  const auto deadline = t0 + std::chrono::duration<double>(o.seconds);
  auto now = t0;
  for (int64_t t = 0; now < deadline; ++t) {
    batch->Step(std::span<const float>(actions).subspan((t % kActionRows) * row, row));
    steps += o.batch;
    for (const BatchStepInfo& info : batch->infos()) episodes += info.reset;
    if ((t & 63) == 0) now = std::chrono::steady_clock::now();
  }
  const double secs = Seconds(std::chrono::steady_clock::now() - t0);
  const double cpu_secs = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf(
      "env=%s batch=%d wall_s=%.2f cpu_s=%.2f steps=%lld episodes=%lld "
      "wall_steps_per_s=%.0f\n",
      spec.name.c_str(), o.batch, secs, cpu_secs, static_cast<long long>(steps),
      static_cast<long long>(episodes), steps / secs);
  std::printf("steps_per_s=%.0f\n", steps / std::max(cpu_secs, 1e-9));
  return Status::Ok();
}

}  // namespace

Command AddBenchCommand(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* bench = app.add_subcommand("bench", "measure environment steps per second");
  bench->add_option("--env", o->env, "environment name")->required();
  bench->add_option("--batch", o->batch, "environments stepped together")
      ->check(CLI::Range(1, 4096));
  bench->add_option("--seconds", o->seconds, "measuring time")->check(CLI::PositiveNumber);
  return {bench, [o] { return RunBench(*o); }};
}

}  // namespace col::envsim
