// col-learner: the learner process of a distributed col run. Takes the same
// config file and training flags as col-train, plus the distributed ones. See
// docs/operations.md. Exit codes as idl/base/main_runner.h.
#include <CLI/CLI.hpp>

#include "idl/base/log.h"
#include "idl/base/main_runner.h"
#include "idl/base/signals.h"
#include "idl/dds/flags.h"
#include "learner/service/learner_service.h"
#include "learner/train/train_command.h"

int main(int argc, char** argv) {
  CLI::App app{
      "col-learner: pre-trains and trains the CoL learner on batches from col-replay, "
      "publishing weights to the actors over DDS"};
  col::learner::LearnerServiceConfig c;
  col::learner::TrainFlags flags(&app, &c.train);
  app.add_option("--learner-id", c.learner_id, "Id of this learner")->capture_default_str();
  app.add_option("--max-in-flight", c.max_in_flight, "Sample requests outstanding")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--publish-every", c.publish_every, "Updates between weight snapshots")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--weights-hold-ms", c.weights_hold_ms,
                 "Longest a due weight snapshot waits for every weights reader to acknowledge "
                 "the previous one, so a lossy reader is not starved by replacements (0 = never "
                 "wait)")
      ->check(CLI::Range(0, 600000))
      ->capture_default_str();
  app.add_option("--request-timeout-ms", c.request_timeout_ms,
                 "Longest the replay may hold a sample request")
      ->capture_default_str();
  app.add_option("--stats-seconds", c.stats_seconds, "Period of stats messages")
      ->capture_default_str();
  app.add_option("--exclusive-check-seconds", c.exclusive_check_seconds,
                 "Seconds to look at start for another learner on the DDS domain, refusing to "
                 "run when one is there (0 = do not look)")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  app.add_option("--checkpoint-seconds", c.checkpoint_seconds,
                 "Also checkpoint every this many seconds of the RL phase (0 = by env steps "
                 "only)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  bool keep_running = false;
  app.add_flag("--no-shutdown-at-end", keep_running,
               "Do not send CONTROL_SHUTDOWN when the env-step budget is reached");
  col::dds::AddDdsFlags(app, &c.dds);
  return col::RunMain("col-learner", app, argc, argv, [&]() -> col::Status {
    c.shutdown_at_end = !keep_running;
    COL_RETURN_IF_ERROR(col::SetupLogging("col-learner", flags.log_level()));
    if (auto s = flags.Resolve(); !s.ok()) {
      return col::InvalidArgument("config refused: " + s.message());
    }
    const std::atomic<bool>& stop = col::InstallStopSignals();
    return col::learner::RunLearner(c, flags.ToToml(), stop);
  });
}
