// col-actor: a rollout actor (or, with --eval, an evaluator) of a distributed
// col run. See docs/operations.md; exit codes as idl/base/main_runner.h.
#include <CLI/CLI.hpp>

#include "actors/actor_service.h"
#include "idl/base/log.h"
#include "idl/base/main_runner.h"
#include "idl/base/signals.h"
#include "idl/base/toml_config.h"
#include "idl/dds/flags.h"

int main(int argc, char** argv) {
  CLI::App app{
      "col-actor: steps environments with the newest policy and streams transitions "
      "to col-replay over DDS"};
  col::actors::ActorServiceConfig c;
  std::string log_level = "info";
  int chunk_steps = c.adder.chunk_steps;
  int flush_ms = static_cast<int>(c.adder.flush_period.count());
  bool no_credit_pacing = false;
  int credit_stale_ms = static_cast<int>(c.credit.stale_after.count());
  bool no_pilot_seat = false;
  int retain_mb = static_cast<int>(c.retention.max_bytes >> 20);
  int resend_ms = static_cast<int>(c.retention.resend_after.count());
  int pilot_timeout_ms = static_cast<int>(c.pilot.takeover.pilot_timeout.count());
  col::SetTomlConfig(app, "--config", "TOML file with these flags as keys");
  app.add_option("--env", c.env, "Environment (registry name or gym id)")->capture_default_str();
  app.add_option("--actor-id", c.actor_id, "Unique id of this actor")->capture_default_str();
  app.add_option("--seed", c.seed, "Base of the episode-seed and noise streams")
      ->capture_default_str();
  app.add_option("--num-envs", c.num_envs, "Environments stepped together")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--noise", c.noise.kind,
                 "Exploration noise (policy: a Gaussian policy's own std, DAPG; the actor then "
                 "takes new weights only between episodes)")
      ->check(CLI::IsMember({"gaussian", "ou", "none", "policy"}))
      ->capture_default_str();
  app.add_option("--noise-sigma", c.noise.sigma, "Gaussian std / OU sigma")->capture_default_str();
  app.add_option("--ou-theta", c.noise.ou_theta, "OU mean reversion")->capture_default_str();
  app.add_option("--chunk-steps", chunk_steps, "Steps per transition chunk")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app.add_option("--flush-ms", flush_ms, "Longest a partial chunk waits before it is sent")
      ->capture_default_str();
  app.add_flag("--no-credit-pacing", no_credit_pacing,
               "Step without pacing by col-replay's insert credit (chunks the replay holds "
               "back are retried)");
  app.add_option("--credit-stale-ms", credit_stale_ms,
                 "Credit older than this is ignored (the actor steps unpaced)")
      ->check(CLI::Range(1, 600000))
      ->capture_default_str();
  app.add_option("--credit-resume-steps", c.credit.resume_steps,
                 "A paused actor resumes when this many transitions are granted (capped to "
                 "half its share)")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  app.add_option("--retain-mb", retain_mb,
                 "Keep sent chunks up to this many MiB until a durable replay checkpoint "
                 "holds them, to send again to a restarted col-replay (0: keep none; needs "
                 "credit pacing)")
      ->check(CLI::Range(0, 1 << 16))
      ->capture_default_str();
  app.add_option("--resend-ms", resend_ms,
                 "Send a chunk col-replay still lacks again after this long (lost on the way)")
      ->check(CLI::Range(100, 600000))
      ->capture_default_str();
  app.add_flag("--no-pilot-seat", no_pilot_seat,
               "Refuse pilots (col-pilot intervene): never stream or hand over control");
  app.add_option("--pilot-timeout-ms", pilot_timeout_ms,
                 "A pilot silent this long loses its watch, and control goes back to the policy")
      ->check(CLI::Range(10, 60000))
      ->capture_default_str();
  app.add_option("--pilot-steps-per-second", c.pilot.steps_per_second,
                 "Real-time pace while a pilot watches (0: the environment's own)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--intervention-segment-steps", c.interventions.segment_steps,
                 "A pilot's steps go to the expert buffer in pieces of at most this many")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_flag("--eval", c.evaluator, "Be an evaluator: deterministic policy on fixed seeds");
  app.add_option("--eval-episodes", c.eval_episodes, "Episodes per evaluation")
      ->capture_default_str();
  app.add_option("--eval-seed", c.eval_seed, "First evaluation seed")->capture_default_str();
  app.add_option("--eval-every-updates", c.eval_every_updates, "Learner steps between evaluations")
      ->capture_default_str();
  app.add_option("--eval-every-seconds", c.eval_every_seconds,
                 "Also evaluate after this many seconds (0: off)")
      ->capture_default_str();
  app.add_option("--max-env-steps", c.max_env_steps, "Stop after this many env steps (0: never)")
      ->capture_default_str();
  app.add_option("--stats-seconds", c.stats_seconds, "Period of stats messages")
      ->capture_default_str();
  app.add_option("--log-level", log_level, std::string("Log level: ") + col::LogLevelNames())
      ->capture_default_str();
  col::dds::AddDdsFlags(app, &c.dds);
  return col::RunMain("col-actor", app, argc, argv, [&]() -> col::Status {
    c.adder.chunk_steps = chunk_steps;
    c.adder.flush_period = std::chrono::milliseconds(flush_ms);
    c.pace_by_credit = !no_credit_pacing;
    c.credit.stale_after = std::chrono::milliseconds(credit_stale_ms);
    c.pilot_seat = !no_pilot_seat;
    c.retention.max_bytes = static_cast<uint64_t>(retain_mb) << 20;
    c.retention.resend_after = std::chrono::milliseconds(resend_ms);
    c.pilot.takeover.pilot_timeout = std::chrono::milliseconds(pilot_timeout_ms);
    COL_RETURN_IF_ERROR(col::SetupLogging("col-actor/" + std::to_string(c.actor_id), log_level));
    const std::atomic<bool>& stop = col::InstallStopSignals();
    return col::actors::RunActor(c, stop);
  });
}
