// col-train: offline learner tools. Each subcommand binds its flags onto an
// options struct and calls one function; new subcommands (the training loop)
// add a Register* function and a branch below.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "learner/tools/bench_update.h"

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

int BenchUpdateCommand(const col::learner::BenchUpdateOptions& o) {
  const auto r = col::learner::RunBenchUpdate(o);
  if (!r.ok()) {
    std::fprintf(stderr, "col-train bench-update: %s\n", r.status().ToString().c_str());
    return 1;
  }
  std::printf(
      "col_update batch=%d hidden=%d layers=%d threads=%d updates=%d seconds=%.3f "
      "cpu_updates_per_s=%.1f\n",
      o.batch, o.hidden, o.layers, o.threads, o.updates, r->seconds, r->cpu_updates_per_s);
  std::printf("updates_per_s=%.1f\n", r->updates_per_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"col-train: offline tools of the col learner"};
  app.require_subcommand(1);
  col::learner::BenchUpdateOptions bench;
  RegisterBenchUpdate(app, &bench);
  CLI11_PARSE(app, argc, argv);
  if (app.got_subcommand("bench-update")) return BenchUpdateCommand(bench);
  return 1;
}
