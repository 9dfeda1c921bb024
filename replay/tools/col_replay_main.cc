// col-replay: the replay process. `serve` runs the DDS replay service
// (replay/service/replay_service.h); `bench` measures the in-process replay;
// `bench-ingest` measures ingest over DDS between real processes.
// Flags bind onto the config structs; `--config FILE` reads the same options from
// a TOML file (the serve options in a [serve] section). See docs/replay.md.
// Exit codes as idl/base/main_runner.h: 0 done, 1 runtime failure, 2 usage or config.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "idl/base/log.h"
#include "idl/base/main_runner.h"
#include "idl/base/signals.h"
#include "idl/base/toml_config.h"
#include "idl/dds/flags.h"
#include "replay/service/replay_service.h"
#include "replay/tools/bench.h"
#include "replay/tools/ingest_bench.h"
#include "replay/tools/inspect.h"

namespace {

col::Status RunBenchCommand(const col::replay::BenchConfig& config) {
  auto result = col::replay::RunBench(config);
  if (!result.ok()) return result.status().WithContext("bench failed");
  const col::replay::BenchResult& r = *result;
  std::printf("per_update512_us=%.2f to_checkpoint_s=%.3f save_checkpoint_s=%.3f\n",
              r.per_update512_us, r.to_checkpoint_s, r.save_checkpoint_s);
  std::printf("insert_per_s=%.0f sample512_us=%.2f per_sample512_us=%.2f\n", r.insert_per_s,
              r.sample512_us, r.per_sample512_us);
  return col::Status::Ok();
}

col::Status RunIngestBenchCommand(const col::replay::IngestBenchConfig& config) {
  if (config.role == "publisher") return col::replay::RunIngestPublisher(config);
  if (config.role == "sampler") return col::replay::RunIngestSampler(config);
  auto result = col::replay::RunIngestBench(config);
  if (!result.ok()) return result.status().WithContext("bench-ingest failed");
  std::printf("replay_cpu_us_per_chunk=%.1f publisher_cpu_us_per_chunk=%.1f\n",
              result->replay_cpu_us_per_chunk, result->publisher_cpu_us_per_chunk);
  std::printf("ingest_per_s=%.0f chunks_per_s=%.0f batches_per_s=%.1f\n", result->ingest_per_s,
              result->chunks_per_s, result->batches_per_s);
  return col::Status::Ok();
}

// Binds the serve flags onto `c`; the rate limiter is set from the simpler
// flags in `ratio` after parsing (see ApplyRateFlags).
struct RateFlags {
  double samples_per_insert = 256.0;
  int64_t min_size = 1000;
  double error_buffer = 25600.0;
  bool block_inserts = false;
  bool no_ratio = false;
};

void AddServeFlags(CLI::App* cmd, col::replay::ReplayServiceConfig* c, RateFlags* r) {
  col::replay::ReplayTableConfig& t = c->table;
  cmd->add_option("--env", c->env, "Environment registry name")->capture_default_str();
  cmd->add_option("--demos", c->demos, "Demonstration file for the expert buffer");
  cmd->add_option("--agent-capacity", t.agent_capacity, "Agent FIFO capacity (transitions)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--selector", t.selector.name, col::replay::SelectorNames())
      ->check(CLI::IsMember({"fixed_ratio", "uniform", "prioritized", "queue"}))
      ->capture_default_str();
  cmd->add_option("--expert-fraction", t.selector.fixed_ratio.expert_fraction,
                  "fixed_ratio: expert share of every training batch")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  auto& per = t.selector.prioritized;
  cmd->add_option("--per-alpha", per.alpha, "prioritized: priority exponent")
      ->capture_default_str();
  cmd->add_option("--per-beta", per.beta, "prioritized: importance-weight exponent")
      ->capture_default_str();
  cmd->add_option("--per-beta-final", per.beta_final, "prioritized: beta after the anneal")
      ->capture_default_str();
  cmd->add_option("--per-beta-anneal-batches", per.beta_anneal_batches,
                  "prioritized: batches of the linear beta schedule (0 = constant)")
      ->capture_default_str();
  cmd->add_option("--per-epsilon", per.epsilon, "prioritized: added to every priority")
      ->capture_default_str();
  cmd->add_option("--per-expert-bonus", per.expert_bonus,
                  "prioritized: extra priority of expert items")
      ->capture_default_str();
  cmd->add_option("--samples-per-insert", r->samples_per_insert,
                  "Rate limiter: transitions sampled per agent transition inserted")
      ->capture_default_str();
  cmd->add_option("--min-size", r->min_size, "Rate limiter: agent inserts before sampling")
      ->capture_default_str();
  cmd->add_option("--error-buffer", r->error_buffer,
                  "Rate limiter: tolerance around the ratio, in sampled transitions")
      ->capture_default_str();
  cmd->add_flag("--block-inserts", r->block_inserts,
                "Rate limiter: also hold actors that run ahead of the learner");
  cmd->add_flag("--no-ratio", r->no_ratio, "Rate limiter: only wait for --min-size");
  cmd->add_option("--max-chunk-steps", t.max_chunk_steps, "Largest accepted chunk")
      ->capture_default_str();
  cmd->add_option("--seed", t.seed, "Seed of the sampling RNG")->capture_default_str();
  cmd->add_option("--checkpoint", c->checkpoint_path, "Checkpoint file ('' = none)");
  cmd->add_option("--checkpoint-seconds", c->checkpoint_seconds,
                  "Seconds between checkpoints (0 = only at shutdown)")
      ->capture_default_str();
  cmd->add_flag("--restore", c->restore, "Restore from --checkpoint at start when it exists");
  cmd->add_option("--stats-seconds", c->stats_seconds, "Seconds between stats messages")
      ->capture_default_str();
  cmd->add_option("--exclusive-check-seconds", c->exclusive_check_seconds,
                  "Seconds to look at start for another col-replay on the DDS domain, refusing "
                  "to run when one is there (0 = do not look)")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  cmd->add_option("--credit-period-ms", c->credit_period_ms,
                  "Period of the insert credit on col/insert_credit, which actors pace by "
                  "(0 = do not publish: actors rely on back-pressure)")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  col::dds::AddDdsFlags(*cmd, &c->dds);
}

col::Status RunServeCommand(col::replay::ReplayServiceConfig c, const RateFlags& r) {
  c.table.rate_limiter =
      r.no_ratio ? col::replay::RateLimiterConfig::MinSize(r.min_size)
                 : col::replay::RateLimiterConfig::SampleToInsertRatio(
                       r.samples_per_insert, r.min_size, r.error_buffer, r.block_inserts);
  const std::atomic<bool>& stop = col::InstallStopSignals();
  return col::replay::RunReplayService(c, stop);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"col-replay: the Cycle-of-Learning replay (expert + agent buffers)"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "Log level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));

  col::SetTomlConfig(app, "--config",
                     "TOML file with the same options (serve options under [serve])");

  col::replay::ReplayServiceConfig serve;
  RateFlags rate;
  CLI::App* serve_cmd = app.add_subcommand(
      "serve", "Serve the replay over DDS: transitions and demonstrations in, batches out");
  AddServeFlags(serve_cmd, &serve, &rate);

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
  bench_cmd->add_option("--checkpoint-dir", bench.checkpoint_dir,
                        "Where to time a checkpoint of the fixed-ratio table (\"\" skips it)");
  bench_cmd->add_flag("--cpu-time", bench.cpu_time,
                      "Report thread CPU time instead of wall time (shared machines)");

  col::replay::IngestBenchConfig ingest;
  CLI::App* ingest_cmd = app.add_subcommand(
      "bench-ingest",
      "Measure transitions/s a real col-replay serve ingests over DDS from publisher processes "
      "while a sampler process asks for batches");
  ingest_cmd->add_option("--publishers", ingest.publishers, "Publisher processes")
      ->capture_default_str();
  ingest_cmd->add_option("--chunk", ingest.chunk_steps, "Steps per TransitionChunk")
      ->capture_default_str();
  ingest_cmd->add_option("--seconds", ingest.seconds, "Measured window per run")
      ->capture_default_str();
  ingest_cmd->add_option("--warmup", ingest.warmup_seconds, "Seconds of ingest before the window")
      ->capture_default_str();
  ingest_cmd->add_option("--runs", ingest.runs, "Repetitions; the median is reported")
      ->capture_default_str();
  ingest_cmd->add_option("--batch-size", ingest.batch_size, "Sampler's batch size")
      ->capture_default_str();
  ingest_cmd
      ->add_option("--batches-per-s", ingest.batches_per_s,
                   "Sampler's request rate (0: as fast as answered, one in flight)")
      ->capture_default_str();
  ingest_cmd
      ->add_option("--agent-capacity", ingest.agent_capacity,
                   "Agent FIFO capacity of the served replay")
      ->capture_default_str();
  col::dds::AddDdsFlags(*ingest_cmd, &ingest.dds);
  ingest_cmd->add_option("--role", ingest.role, "internal: run as a publisher or the sampler")
      ->group("");
  ingest_cmd->add_option("--actor-id", ingest.actor_id, "internal: publisher's actor id")
      ->group("");

  std::string inspect_path;
  CLI::App* inspect_cmd = app.add_subcommand(
      "inspect",
      "Print what a replay checkpoint holds: buffer sizes, counters, rejections by reason and "
      "agent rows stored twice, as one line of key=value pairs");
  inspect_cmd->add_option("checkpoint", inspect_path, "Replay checkpoint file")->required();

  return col::RunMain("col-replay", app, argc, argv, [&]() -> col::Status {
    if (inspect_cmd->parsed()) {
      COL_ASSIGN_OR_RETURN(col::replay::CheckpointSummary summary,
                           col::replay::SummarizeCheckpoint(inspect_path));
      std::printf("%s\n", col::replay::FormatSummary(summary).c_str());
      return col::Status::Ok();
    }
    COL_RETURN_IF_ERROR(col::SetupLogging("col-replay", log_level));
    if (serve_cmd->parsed()) return RunServeCommand(serve, rate);
    if (bench_cmd->parsed()) return RunBenchCommand(bench);
    if (ingest_cmd->parsed()) return RunIngestBenchCommand(ingest);
    return col::InvalidArgument("no subcommand");  // require_subcommand(1) rules it out
  });
}
