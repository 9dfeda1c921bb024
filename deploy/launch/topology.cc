#include "deploy/launch/topology.h"

#include <fmt/format.h>

#include <algorithm>

namespace col::launch {
namespace {

std::string Fmt(double v) { return fmt::format("{}", v); }

// DAPG over DDS: agent rows the actors may insert beyond what the learner has
// taken from the queue (the rate limiter's error buffer at 1 sample per insert).
// What they step while the learner takes an iteration is of the old policy and
// dropped, so this bounds that waste; it must exceed the learner's request of
// 100 rows and an actor's chunk.
constexpr int kOnPolicyLead = 1000;

void Append(std::vector<std::string>* args, std::initializer_list<std::string> more) {
  args->insert(args->end(), more.begin(), more.end());
}

}  // namespace

uint64_t EvalEveryUpdates(const learner::TrainConfig& train) {
  // DAPG: an update is an iteration on trajectories_per_iteration whole episodes
  // (far more env steps than eval_every): every iteration is evaluated.
  if (learner::IsDapg(train)) return 1;
  return static_cast<uint64_t>(
      std::max(1.0, static_cast<double>(train.eval_every) * train.learner.updates_per_env_step));
}

Topology BuildTopology(const learner::TrainConfig& train, const LaunchOptions& o,
                       const LaunchContext& ctx) {
  const std::string& out = train.out;
  auto with_dds = [&](std::vector<std::string> a, const std::string& identity,
                      bool restart = false) {
    // A restarted child must not open the shared-memory port of the
    // process it replaces: Fast DDS 2.9 reuses the port number, deletes the dead
    // one's segment, and the live peers keep writing into the deleted one, so the
    // new process never hears them (eProsima/Fast-DDS#4728; seen here as a run
    // stuck after 3 replay kills). It talks over UDP loopback instead.
    const std::string profile =
        restart && ctx.dds_profile == "local" && ctx.dds_profile_file.empty() ? "local-udp"
                                                                              : ctx.dds_profile;
    Append(&a, {"--dds-domain", std::to_string(ctx.dds_domain), "--dds-profile", profile});
    if (!ctx.dds_profile_file.empty()) Append(&a, {"--dds-profile-file", ctx.dds_profile_file});
    if (!ctx.launcher_guid.empty()) Append(&a, {"--control-from", ctx.launcher_guid});
    if (!ctx.security_root.empty()) Append(&a, {"--security", ctx.security_root + "/" + identity});
    return a;
  };
  auto with_log = [&](std::vector<std::string> a) {
    Append(&a, {"--log-level", ctx.log_level});
    if (o.stats_seconds > 0) Append(&a, {"--stats-seconds", Fmt(o.stats_seconds)});
    return a;
  };
  const auto& L = train.learner;
  const double samples_per_insert = L.updates_per_env_step * L.batch_size;

  Topology t;
  // The server first: clients ping it every 250 ms until they are matched.
  if (ctx.discovery_server) t.children.push_back(*ctx.discovery_server);

  // col-replay takes --log-level before its subcommand.
  std::vector<std::string> replay_args = {"--log-level",
                                          ctx.log_level,
                                          "serve",
                                          "--env",
                                          train.env,
                                          "--seed",
                                          std::to_string(train.seed),
                                          "--agent-capacity",
                                          std::to_string(train.agent_capacity),
                                          "--selector",
                                          learner::ReplaySelectorFor(train),
                                          "--expert-fraction",
                                          Fmt(L.expert_fraction),
                                          "--per-alpha",
                                          Fmt(train.per_alpha),
                                          "--per-beta",
                                          Fmt(train.per_beta),
                                          "--per-epsilon",
                                          Fmt(train.per_epsilon),
                                          "--checkpoint",
                                          out + "/checkpoints/replay.ckpt",
                                          "--checkpoint-seconds",
                                          Fmt(o.replay_checkpoint_seconds)};
  if (learner::IsDapg(train)) {
    // On-policy: every row is taken once, as it comes (1 sample per insert), and
    // the actors run at most kOnPolicyLead rows ahead of the learner: while it
    // takes an iteration they wait instead of stepping with the old policy.
    Append(&replay_args, {"--samples-per-insert", "1", "--min-size", "1", "--error-buffer",
                          std::to_string(kOnPolicyLead), "--block-inserts"});
  } else {
    Append(&replay_args, {"--samples-per-insert", Fmt(samples_per_insert), "--min-size",
                          std::to_string(train.min_replay_size),
                          // actors wait for the learner: holds the update-to-data ratio
                          "--block-inserts"});
  }
  if (!train.demos.empty()) Append(&replay_args, {"--demos", train.demos});
  if (o.stats_seconds > 0) Append(&replay_args, {"--stats-seconds", Fmt(o.stats_seconds)});
  if (train.resume) replay_args.push_back("--restore");
  // A crashed replay comes back from its checkpoint; the actors send it again what
  // that lacks (docs/reliability.md, "A killed replay"). The participant that
  // died may still be in the Discovery Server's table for its lease: no
  // one-topology check on a restart.
  ChildSpec replay{"col-replay",
                   ctx.bin_dir + "/col-replay",
                   with_dds(replay_args, "replay"),
                   out + "/logs/col-replay.log",
                   true,
                   10};
  if (!train.resume) replay_args.push_back("--restore");
  Append(&replay_args, {"--exclusive-check-seconds", "0"});
  replay.restart_args = with_dds(replay_args, "replay", /*restart=*/true);
  t.children.push_back(std::move(replay));

  std::vector<std::string> learner_args = {"--config",
                                           ctx.config_path,
                                           "--out",
                                           out,
                                           "--publish-every",
                                           std::to_string(o.publish_every),
                                           "--checkpoint-seconds",
                                           Fmt(o.learner_checkpoint_seconds)};
  if (train.resume) learner_args.push_back("--resume");
  // The children obey only the launcher, which sends the shutdown once the learner is done.
  if (!ctx.launcher_guid.empty()) learner_args.push_back("--no-shutdown-at-end");
  // A crashed learner resumes from its newest checkpoint (by time or env steps); the
  // actors keep their weights meanwhile and take the restarted one's.
  ChildSpec learner{"col-learner",
                    ctx.bin_dir + "/col-learner",
                    with_log(with_dds(learner_args, "learner")),
                    out + "/logs/col-learner.log",
                    true,
                    10};
  if (!train.resume) learner_args.push_back("--resume");
  Append(&learner_args, {"--exclusive-check-seconds", "0"});
  learner.restart_args = with_log(with_dds(learner_args, "learner", /*restart=*/true));
  t.children.push_back(std::move(learner));

  for (int i = 0; i < o.actors; ++i) {
    const std::string name = fmt::format("col-actor-{}", i);
    t.actor_names.push_back(name);
    const std::vector<std::string> actor_args = {
        "--env",         train.env,
        "--actor-id",    std::to_string(i),
        "--seed",        std::to_string(train.seed * 1000 + static_cast<uint64_t>(i)),
        "--num-envs",    std::to_string(train.num_envs),
        "--noise",       train.noise,
        "--noise-sigma", Fmt(train.noise_sigma),
        "--ou-theta",    Fmt(train.ou_theta)};
    const std::string identity = fmt::format("actor-{}", i);
    ChildSpec actor{name,
                    ctx.bin_dir + "/col-actor",
                    with_log(with_dds(actor_args, identity)),
                    out + "/logs/" + name + ".log",
                    true,
                    10};
    actor.restart_args = with_log(with_dds(actor_args, identity, /*restart=*/true));
    t.children.push_back(std::move(actor));
  }
  const uint64_t eval_every_updates = EvalEveryUpdates(train);
  for (int j = 0; j < o.evaluators; ++j) {
    const std::string name = fmt::format("col-evaluator-{}", j);
    t.actor_names.push_back(name);
    const std::vector<std::string> eval_args = {"--env",
                                                train.env,
                                                "--eval",
                                                "--actor-id",
                                                std::to_string(1000 + j),
                                                "--eval-episodes",
                                                std::to_string(train.eval_episodes),
                                                "--eval-seed",
                                                std::to_string(train.eval_seed),
                                                "--eval-every-updates",
                                                std::to_string(eval_every_updates)};
    const std::string identity = fmt::format("evaluator-{}", j);
    ChildSpec evaluator{name,
                        ctx.bin_dir + "/col-actor",
                        with_log(with_dds(eval_args, identity)),
                        out + "/logs/" + name + ".log",
                        true,
                        10};
    evaluator.restart_args = with_log(with_dds(eval_args, identity, /*restart=*/true));
    t.children.push_back(std::move(evaluator));
  }
  return t;
}

}  // namespace col::launch
