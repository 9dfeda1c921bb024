// The topology col-launch starts, as data: BuildTopology turns the run's
// TrainConfig and col-launch's own options into every child's command line
// (col-replay, col-learner, the actors, the evaluators, and the Discovery Server
// when there is one), in start order. No processes, files or DDS: col-launch's
// main resolves the environment (bin folder, DDS domain, rendered profile),
// calls it, and hands the children to the Supervisor; tests check the flags.
//
// Pure functions of their arguments: safe from any thread.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "deploy/launch/supervisor.h"
#include "learner/train/train_config.h"

namespace col::launch {

// col-launch's own flags (the training flags bind onto TrainConfig).
struct LaunchOptions {
  int actors = 2;          // rollout actor processes
  int evaluators = 1;      // evaluator processes
  double max_seconds = 0;  // orderly shutdown after this long (0: run to the budget)
  std::string bin_dir;     // where col-replay, col-learner, col-actor are ("" = next to col-launch)
  bool plot = true;        // draw OUT/figure.png with deploy/plot.py at the end
  double replay_checkpoint_seconds = 60;   // replay checkpoint period
  double learner_checkpoint_seconds = 60;  // learner checkpoint period in the RL phase
  int publish_every = 50;                  // learner updates between weight snapshots
  double stats_seconds = 0;                // every child's col/stats period (0: each one's default)
  // ADDR[:PORT]: run fast-discovery-server there (one of this host's IPv4
  // addresses) and give every process the discovery-server profile ("": none).
  std::string discovery_server;
};

// What main resolved before the topology can be written down.
struct LaunchContext {
  std::string bin_dir;                // folder of the col binaries (resolved, not "")
  std::string config_path;            // the resolved TrainConfig as TOML, read by col-learner
  std::string log_level = "info";     // every child's --log-level
  int dds_domain = 0;                 // every child's --dds-domain
  std::string dds_profile = "local";  // every child's --dds-profile
  std::string dds_profile_file;       // every child's --dds-profile-file ("" = none)
  // col-launch's own participant's GUID prefix: every child's --control-from, so
  // the children obey col/control only from the launcher ("" = from any).
  std::string launcher_guid;
  // DDS Security: the folder deploy/security/make-credentials.sh made; each
  // child gets --security ROOT/<its identity> (replay, learner, actor-<i>,
  // evaluator-<j>) ("" = no security).
  std::string security_root;
  // The Discovery Server child, started first (clients ping it until matched).
  std::optional<ChildSpec> discovery_server;
};

struct Topology {
  // Every child in start order: the Discovery Server (if any), col-replay,
  // col-learner, the actors "col-actor-<i>", the evaluators "col-evaluator-<j>".
  std::vector<ChildSpec> children;
  // The actors' and evaluators' names, stopped first at shutdown.
  std::vector<std::string> actor_names;
};

// The children of a run with `train` (its out folder, env, seeds, replay and
// actor settings) and `options`. Logs go to OUT/logs/<name>.log, the replay
// checkpoint to OUT/checkpoints/replay.ckpt; every child restarts on a crash (10
// times), the replay and the learner from their checkpoints.
Topology BuildTopology(const learner::TrainConfig& train, const LaunchOptions& options,
                       const LaunchContext& context);

// Learner updates between evaluations: eval_every env steps at the configured
// updates per env step (at least 1); 1 for DAPG (each iteration is evaluated).
uint64_t EvalEveryUpdates(const learner::TrainConfig& train);

}  // namespace col::launch
