// col-train: the whole CoL loop in one process (no subcommand:
// `col-train --config FILE --out DIR [...]`), and offline learner tools as
// subcommands (`col-train bench-update ...`). Each binds its flags onto an
// options struct and calls one function.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "deploy/train/trainer.h"
#include "idl/base/log.h"
#include "idl/base/main_runner.h"
#include "idl/base/signals.h"
#include "learner/tools/bench_update.h"
#include "learner/train/train_command.h"

namespace {

void RegisterBenchUpdate(CLI::App& app, col::learner::BenchUpdateOptions* o) {
  CLI::App* sub = app.add_subcommand(
      "bench-update", "Time one CoL update (critic + actor + Polyak) on a synthetic batch");
  sub->add_option("--batch", o->batch, "Transitions per update")->capture_default_str();
  sub->add_option("--hidden", o->hidden, "Hidden layer width")->capture_default_str();
  sub->add_option("--layers", o->layers, "Hidden layers per network")->capture_default_str();
  sub->add_option("--obs", o->obs_dim, "Observation dim")->capture_default_str();
  sub->add_option("--act", o->action_dim, "Action dim")->capture_default_str();
  sub->add_option("--threads", o->threads, "Eigen threads")->capture_default_str();
  sub->add_option("--updates", o->updates, "Timed updates")->capture_default_str();
  sub->add_option("--warmup", o->warmup, "Untimed updates first")->capture_default_str();
}

col::Status BenchUpdateCommand(const col::learner::BenchUpdateOptions& o) {
  COL_ASSIGN_OR_RETURN(const auto r, col::learner::RunBenchUpdate(o));
  std::printf(
      "col_update batch=%d hidden=%d layers=%d threads=%d updates=%d seconds=%.3f "
      "cpu_updates_per_s=%.1f\n",
      o.batch, o.hidden, o.layers, o.threads, o.updates, r.seconds, r.cpu_updates_per_s);
  std::printf("updates_per_s=%.1f\n", r.updates_per_s);
  return col::Status::Ok();
}

col::Status TrainCommand(col::learner::TrainFlags& flags, const col::learner::TrainConfig& config) {
  COL_RETURN_IF_ERROR(col::SetupLogging("col-train", flags.log_level()));
  if (auto s = flags.Resolve(); !s.ok()) {
    return col::InvalidArgument("config refused: " + s.message());
  }
  const std::atomic<bool>& stop = col::InstallStopSignals();
  COL_RETURN_IF_ERROR(col::train::RunTraining(config, flags.ToToml(), &stop));
  spdlog::info("done: {}/metrics.csv, {}/episodes.csv, {}/checkpoints/", config.out, config.out,
               config.out);
  return col::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"col-train: trains CoL (or a baseline) in one process; subcommands are tools"};
  col::learner::TrainConfig train;
  col::learner::TrainFlags flags(&app, &train);
  col::learner::BenchUpdateOptions bench;
  RegisterBenchUpdate(app, &bench);
  return col::RunMain("col-train", app, argc, argv, [&]() -> col::Status {
    if (app.got_subcommand("bench-update")) return BenchUpdateCommand(bench);
    return TrainCommand(flags, train);
  });
}
