// col-replay: the replay process. Subcommands: `bench` measures the in-process
// replay; the DDS service is added as another subcommand (`serve`) with its own
// config struct bound below in the same way.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "idl/base/log.h"
#include "replay/tools/bench.h"

namespace {

int RunBenchCommand(const col::replay::BenchConfig& config) {
  auto result = col::replay::RunBench(config);
  if (!result.ok()) {
    spdlog::error("bench failed: {}", result.status().ToString());
    return 1;
  }
  const col::replay::BenchResult& r = *result;
  std::printf("per_update512_us=%.2f\n", r.per_update512_us);
  std::printf("insert_per_s=%.0f sample512_us=%.2f per_sample512_us=%.2f\n", r.insert_per_s,
              r.sample512_us, r.per_sample512_us);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"col-replay: the Cycle-of-Learning replay (expert + agent buffers)"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "Log level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));

  col::replay::BenchConfig bench;
  CLI::App* bench_cmd = app.add_subcommand(
      "bench", "Measure inserts/s and batch latencies on synthetic lander-shaped data");
  bench_cmd->add_option("--runs", bench.runs, "Repetitions; the median is reported");
  bench_cmd->add_option("--insert-transitions", bench.insert_transitions,
                        "Transitions inserted per insert run");
  bench_cmd->add_option("--chunk-steps", bench.chunk_steps, "Steps per TransitionChunk");
  bench_cmd->add_option("--fixed-ratio-items", bench.fixed_ratio_items,
                        "Agent items in the fixed-ratio table");
  bench_cmd->add_option("--per-items", bench.per_items, "Items in the prioritized table");
  bench_cmd->add_option("--batch-size", bench.batch_size, "Batch size");
  bench_cmd->add_option("--iterations", bench.iterations, "Batches per run");
  bench_cmd->add_option("--seed", bench.seed, "Seed of data and tables");
  bench_cmd->add_flag("--cpu-time", bench.cpu_time,
                      "Report thread CPU time instead of wall time (shared machines)");

  CLI11_PARSE(app, argc, argv);
  if (col::Status st = col::SetupLogging("col-replay", log_level); !st.ok()) {
    std::fprintf(stderr, "%s\n", st.ToString().c_str());
    return 2;
  }
  if (bench_cmd->parsed()) return RunBenchCommand(bench);
  return 2;
}
