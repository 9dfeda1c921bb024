// col-launch: brings up a whole col topology on this machine (col-replay,
// col-learner, N actors, evaluators) on a private DDS domain, shows one
// progress line, restarts crashed actors, shuts everything down in order on
// Ctrl-C or when the learner's budget is reached, and draws the figure. With
// --discovery-server it also runs a Discovery Server and makes every process
// its client (hosts without multicast, docs/deploy.md).
// See docs/operations.md.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <thread>

#include "deploy/launch/discovery_server.h"
#include "deploy/launch/supervisor.h"
#include "idl/base/log.h"
#include "idl/base/signals.h"
#include "idl/dds/flags.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
#include "learner/train/metrics.h"
#include "learner/train/progress.h"
#include "learner/train/train_command.h"

namespace {

using Clock = std::chrono::steady_clock;
using col::launch::ChildSpec;

struct LaunchOptions {
  int actors = 2;          // rollout actor processes
  int evaluators = 1;      // evaluator processes
  double max_seconds = 0;  // orderly shutdown after this long (0: run to the budget)
  std::string bin_dir;     // where col-replay, col-learner, col-actor are ("" = next to col-launch)
  bool plot = true;        // draw OUT/figure.png with deploy/plot.py at the end
  double replay_checkpoint_seconds = 60;  // replay checkpoint period
  int publish_every = 50;                 // learner updates between weight snapshots
  double stats_seconds = 0;               // every child's col/stats period (0: each one's default)
  // ADDR[:PORT]: run fast-discovery-server there (one of this host's IPv4
  // addresses) and give every process the discovery-server profile ("": none).
  std::string discovery_server;
};

std::string SelfDir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

std::string Fmt(double v) { return fmt::format("{}", v); }

// Everything col-launch shows in its progress line, from col/stats and col/episodes.
struct View {
  uint64_t env_steps = 0;
  double transitions_per_s = 0;
  std::string phase = "starting";
  uint64_t updates = 0;
  std::map<uint32_t, uint64_t> lag;            // actor id -> policy lag
  std::map<uint32_t, col::ActorStats> actors;  // training actor id -> its newest stats
  std::optional<double> last_eval;
  std::map<uint64_t, std::vector<double>> evals;  // learner step -> returns
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"col-launch: runs col-replay, col-learner, actors and evaluators on this machine"};
  col::learner::TrainConfig train;
  col::learner::TrainFlags flags(&app, &train);
  LaunchOptions o;
  col::dds::ParticipantConfig dds;
  dds.domain_id = 1 + static_cast<int>(::getpid() % 200);  // private per run unless given
  app.add_option("--actors", o.actors, "Rollout actor processes")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--evaluators", o.evaluators, "Evaluator processes")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();
  app.add_option("--max-seconds", o.max_seconds, "Stop in order after this long (0: never)")
      ->capture_default_str();
  app.add_option("--bin-dir", o.bin_dir, "Folder of the col binaries (default: col-launch's own)");
  app.add_option("--replay-checkpoint-seconds", o.replay_checkpoint_seconds,
                 "Replay checkpoint period")
      ->capture_default_str();
  app.add_option("--publish-every", o.publish_every, "Learner updates between weight snapshots")
      ->capture_default_str();
  app.add_option("--stats-seconds", o.stats_seconds,
                 "Period of every child's col/stats messages (0: each one's default, 1-2 s)")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_option("--discovery-server", o.discovery_server,
                 "Start a Discovery Server (fast-discovery-server) on ADDR[:PORT] (port 11811 "
                 "if omitted; ADDR: an IPv4 address of this host) and make every process its "
                 "client (profile discovery-server, rendered into OUT/dds/); replaces "
                 "--dds-profile and --dds-profile-file");
  bool no_plot = false;
  app.add_flag("--no-plot", no_plot, "Do not draw the figure at the end");
  col::dds::AddDdsFlags(app, &dds);
  CLI11_PARSE(app, argc, argv);
  o.plot = !no_plot;
  if (auto s = col::SetupLogging("col-launch", flags.log_level()); !s.ok()) {
    std::fprintf(stderr, "col-launch: %s\n", s.ToString().c_str());
    return 2;
  }
  if (auto s = flags.Resolve(); !s.ok()) {
    std::fprintf(stderr, "col-launch: config refused: %s\n", s.ToString().c_str());
    return 2;
  }
  if (o.bin_dir.empty()) o.bin_dir = SelfDir();
  for (const char* b : {"col-replay", "col-learner", "col-actor"}) {
    if (!std::filesystem::exists(o.bin_dir + "/" + b)) {
      std::fprintf(stderr, "col-launch: %s/%s not found (build first, or pass --bin-dir)\n",
                   o.bin_dir.c_str(), b);
      return 2;
    }
  }
  auto domain = col::dds::ResolveDomainId(dds);
  if (!domain.ok()) {
    std::fprintf(stderr, "col-launch: %s\n", domain.status().ToString().c_str());
    return 2;
  }
  dds.domain_id = *domain;

  const std::string out = train.out;
  std::filesystem::create_directories(out + "/logs");
  std::filesystem::create_directories(out + "/checkpoints");
  std::optional<ChildSpec> discovery_server;
  if (!o.discovery_server.empty()) {
    if (app.count("--dds-profile") > 0 || app.count("--dds-profile-file") > 0) {
      std::fprintf(stderr,
                   "col-launch: --discovery-server renders its own profile; drop --dds-profile "
                   "and --dds-profile-file\n");
      return 2;
    }
    auto addr = col::launch::ParseDiscoveryServerAddress(o.discovery_server);
    if (!addr.ok()) {
      std::fprintf(stderr, "col-launch: %s\n", addr.status().ToString().c_str());
      return 2;
    }
    auto files = col::launch::FindDiscoveryServerFiles(o.bin_dir, COL_SOURCE_DIR);
    if (!files.ok()) {
      std::fprintf(stderr, "col-launch: %s\n", files.status().ToString().c_str());
      return 2;
    }
    std::filesystem::create_directories(out + "/dds");
    const std::string profile_path = out + "/dds/discovery-server.xml";
    if (auto st = col::launch::RenderDiscoveryServerProfile(*files, *addr, profile_path);
        !st.ok()) {
      std::fprintf(stderr, "col-launch: %s\n", st.ToString().c_str());
      return 2;
    }
    dds.profile = "discovery-server";
    dds.profile_file = profile_path;
    discovery_server = col::launch::DiscoveryServerChild(*files, *addr, profile_path,
                                                         out + "/logs/discovery-server.log");
  }
  const std::string config_path = out + "/config.toml";
  {
    std::ofstream f(config_path);
    f << flags.ToToml();
  }
  const std::vector<std::string> dds_args = {"--dds-domain", std::to_string(dds.domain_id),
                                             "--dds-profile", dds.profile};
  auto with_dds = [&](std::vector<std::string> a) {
    a.insert(a.end(), dds_args.begin(), dds_args.end());
    if (!dds.profile_file.empty()) a.insert(a.end(), {"--dds-profile-file", dds.profile_file});
    return a;
  };
  auto with_log = [&](std::vector<std::string> a) {
    a.insert(a.end(), {"--log-level", flags.log_level()});
    if (o.stats_seconds > 0) a.insert(a.end(), {"--stats-seconds", Fmt(o.stats_seconds)});
    return a;
  };
  const auto& L = train.learner;
  const double samples_per_insert = L.updates_per_env_step * L.batch_size;

  col::launch::Supervisor sup({"COL_DDS_DOMAIN=" + std::to_string(dds.domain_id)});
  // col-replay takes --log-level before its subcommand.
  std::vector<std::string> replay_args = {
      "--log-level",
      flags.log_level(),
      "serve",
      "--env",
      train.env,
      "--seed",
      std::to_string(train.seed),
      "--agent-capacity",
      std::to_string(train.agent_capacity),
      "--selector",
      col::learner::ReplaySelectorFor(train),
      "--expert-fraction",
      Fmt(L.expert_fraction),
      "--per-alpha",
      Fmt(train.per_alpha),
      "--per-beta",
      Fmt(train.per_beta),
      "--per-epsilon",
      Fmt(train.per_epsilon),
      "--samples-per-insert",
      Fmt(samples_per_insert),
      "--min-size",
      std::to_string(train.min_replay_size),
      "--block-inserts",  // actors wait for the learner: holds the update-to-data ratio
      "--checkpoint",
      out + "/checkpoints/replay.ckpt",
      "--checkpoint-seconds",
      Fmt(o.replay_checkpoint_seconds)};
  if (!train.demos.empty()) replay_args.insert(replay_args.end(), {"--demos", train.demos});
  if (o.stats_seconds > 0)
    replay_args.insert(replay_args.end(), {"--stats-seconds", Fmt(o.stats_seconds)});
  if (train.resume) replay_args.push_back("--restore");
  std::vector<ChildSpec> specs;
  // The server first: clients ping it every 250 ms until they are matched.
  if (discovery_server) specs.push_back(*discovery_server);
  specs.push_back({"col-replay", o.bin_dir + "/col-replay", with_dds(replay_args),
                   out + "/logs/col-replay.log", false, 0});
  std::vector<std::string> learner_args = {
      "--config", config_path, "--out", out, "--publish-every", std::to_string(o.publish_every)};
  if (train.resume) learner_args.push_back("--resume");
  specs.push_back({"col-learner", o.bin_dir + "/col-learner", with_log(with_dds(learner_args)),
                   out + "/logs/col-learner.log", false, 0});
  std::vector<std::string> actor_names;
  for (int i = 0; i < o.actors; ++i) {
    const std::string name = fmt::format("col-actor-{}", i);
    actor_names.push_back(name);
    specs.push_back(
        {name, o.bin_dir + "/col-actor",
         with_log(
             with_dds({"--env", train.env, "--actor-id", std::to_string(i), "--seed",
                       std::to_string(train.seed * 1000 + static_cast<uint64_t>(i)), "--num-envs",
                       std::to_string(train.num_envs), "--noise", train.noise, "--noise-sigma",
                       Fmt(train.noise_sigma), "--ou-theta", Fmt(train.ou_theta)})),
         out + "/logs/" + name + ".log", true, 10});
  }
  const uint64_t eval_every_updates = static_cast<uint64_t>(
      std::max(1.0, static_cast<double>(train.eval_every) * L.updates_per_env_step));
  for (int j = 0; j < o.evaluators; ++j) {
    const std::string name = fmt::format("col-evaluator-{}", j);
    actor_names.push_back(name);
    specs.push_back(
        {name, o.bin_dir + "/col-actor",
         with_log(with_dds({"--env", train.env, "--eval", "--actor-id", std::to_string(1000 + j),
                            "--eval-episodes", std::to_string(train.eval_episodes), "--eval-seed",
                            std::to_string(train.eval_seed), "--eval-every-updates",
                            std::to_string(eval_every_updates)})),
         out + "/logs/" + name + ".log", true, 10});
  }

  const std::atomic<bool>& stop = col::InstallStopSignals();
  // The progress view subscribes on the same domain.
  col::dds::ParticipantConfig view_dds = dds;
  view_dds.name = "col-launch";
  auto participant = col::dds::Participant::Create(view_dds);
  if (!participant.ok()) {
    spdlog::error("{}", participant.status().ToString());
    return 1;
  }
  auto stats_reader = col::dds::Reader<col::Stats>::Create(**participant, col::dds::kStats);
  auto episode_reader =
      col::dds::Reader<col::EpisodeSummary>::Create(**participant, col::dds::kEpisodes);
  if (!stats_reader.ok() || !episode_reader.ok()) {
    spdlog::error("cannot subscribe to col/stats or col/episodes");
    return 1;
  }
  for (const ChildSpec& s : specs) {
    if (auto st = sup.Start(s); !st.ok()) {
      spdlog::error("{}", st.ToString());
      return 1;
    }
  }
  spdlog::info("run folder {}, DDS domain {}, profile {}, {} actors, {} evaluators{}", out,
               dds.domain_id, dds.profile, o.actors, o.evaluators,
               discovery_server ? ", Discovery Server " + o.discovery_server : "");

  View view;
  col::learner::ProgressLine progress(train.progress_seconds, isatty(STDERR_FILENO) != 0);
  const auto start = Clock::now();
  int rc = 0;
  bool learner_done = false;
  std::string reason;
  while (true) {
    if (stop.load()) {
      reason = "interrupted";
      break;
    }
    if (o.max_seconds > 0 &&
        std::chrono::duration<double>(Clock::now() - start).count() >= o.max_seconds) {
      reason = fmt::format("time limit of {} s reached", o.max_seconds);
      break;
    }
    for (const auto& e : sup.Poll()) {
      if (e.name == "col-learner") {
        learner_done = true;
        if (e.exit_code != 0 || e.signal != 0) rc = 1;
        reason = rc == 0 ? "learner finished its budget" : "col-learner failed (see its log)";
      } else if (e.name == "col-replay") {
        // Exit 0: the learner's CONTROL_SHUTDOWN at the end of the budget reached
        // the replay first; the learner follows.
        if (e.exit_code != 0 || e.signal != 0) {
          rc = 1;
          reason = "col-replay failed (see its log)";
        }
      } else {
        spdlog::warn("{} exited for good (code {}, signal {})", e.name, e.exit_code, e.signal);
      }
    }
    if (!reason.empty()) break;
    if (auto stats = stats_reader->WaitTake(std::chrono::milliseconds(100)); stats.ok()) {
      for (const col::Stats& s : *stats) {
        if (s.has_replay()) {
          view.env_steps = s.replay().inserts_total();
          view.transitions_per_s = s.replay().inserts_per_s();
        } else if (s.has_learner()) {
          view.phase = s.learner().phase();
          view.updates = s.learner().step();
        } else if (s.has_actor() && !s.actor().evaluator()) {
          view.lag[s.actor().actor_id()] = s.actor().policy_lag();
          view.actors[s.actor().actor_id()] = s.actor();
        }
      }
    }
    if (auto eps = episode_reader->Take(); eps.ok()) {
      for (const col::EpisodeSummary& e : *eps) {
        if (!e.evaluation()) continue;
        auto& v = view.evals[e.learner_step()];
        v.push_back(e.episode_return());
        if (static_cast<int>(v.size()) == train.eval_episodes) {
          view.last_eval = col::learner::ComputeMeanStderr(v).mean;
          view.evals.erase(e.learner_step());
        }
      }
    }
    uint64_t max_lag = 0;
    for (const auto& [id, lag] : view.lag) max_lag = std::max(max_lag, lag);
    col::learner::ProgressState p;
    p.phase = view.phase;
    p.env_steps = view.env_steps;
    p.env_steps_total = static_cast<uint64_t>(train.env_steps);
    p.updates = view.updates;
    p.pretrain_total = static_cast<uint64_t>(train.learner.pretrain_steps);
    p.pretrain_done = view.phase == "pretrain" ? view.updates : p.pretrain_total;
    p.last_eval = view.last_eval;
    p.extra = fmt::format("replay {:.0f} trans/s | lag {}", view.transitions_per_s, max_lag);
    progress.Update(p);
  }
  progress.Finish();
  spdlog::info("stopping: {}", reason);
  for (const auto& [id, a] : view.actors) {
    if (a.weights_received() > 0) {
      spdlog::info(
          "actor {}: weights publish-to-use latency p50 {:.2f} ms, p90 {:.2f} ms over {} "
          "snapshots",
          id, a.weights_latency_p50_ms(), a.weights_latency_p90_ms(), a.weights_received());
    }
    spdlog::info("actor {}: pacing {}, {} credit pauses ({:.1f} s paused), {} write retries", id,
                 a.pacing().empty() ? "-" : a.pacing(), a.credit_pauses(), a.credit_wait_s(),
                 a.write_retries());
  }
  // Orderly shutdown: actors first (their last chunks reach the replay), then the
  // learner (final checkpoint), then the replay (final checkpoint). After the
  // learner's own CONTROL_SHUTDOWN most are already gone.
  const auto grace = std::chrono::milliseconds(learner_done ? 15000 : 10000);
  if (learner_done) {
    const auto until = Clock::now() + std::chrono::seconds(10);
    while (!sup.RunningNames().empty() && Clock::now() < until) {
      sup.Poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  sup.Stop(actor_names, grace);
  sup.Stop({"col-learner"}, std::chrono::milliseconds(30000));
  sup.Stop({"col-replay"}, std::chrono::milliseconds(30000));
  // Last: the others need it to the end to see each other's shutdown.
  sup.Stop({"discovery-server"}, std::chrono::milliseconds(5000));
  stats_reader = col::Status(col::Cancelled("closed"));
  episode_reader = col::Status(col::Cancelled("closed"));
  participant = col::Status(col::Cancelled("closed"));
  if (std::system("fastdds shm clean >/dev/null 2>&1") != 0) {
    spdlog::debug("fastdds shm clean did not run");
  }
  if (o.plot && std::filesystem::exists(out + "/metrics.csv")) {
    const std::string cmd = fmt::format("/usr/bin/python3 {}/deploy/plot.py {} --out {}/figure.png",
                                        COL_SOURCE_DIR, out, out);
    if (std::system(cmd.c_str()) != 0) spdlog::warn("plot failed: {}", cmd);
  }
  std::printf(
      "col-launch: %s\n  metrics:     %s/metrics.csv\n  episodes:    %s/episodes.csv\n"
      "  checkpoints: %s/checkpoints/\n  logs:        %s/logs/\n  figure:      %s/figure.png\n",
      reason.c_str(), out.c_str(), out.c_str(), out.c_str(), out.c_str(), out.c_str());
  return rc;
}
