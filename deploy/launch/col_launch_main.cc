// col-launch: brings up a whole col topology on this machine (col-replay,
// col-learner, N actors, evaluators) on a private DDS domain, shows one
// progress line, restarts crashed actors, shuts everything down in order on
// Ctrl-C or when the learner's budget is reached, and draws the figure. With
// --discovery-server it also runs a Discovery Server and makes every process
// its client (hosts without multicast, docs/deploy.md). The children's command
// lines are deploy/launch/topology.h's; this file resolves the environment and
// supervises. Exit codes as idl/base/main_runner.h. See docs/operations.md.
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
#include "deploy/launch/topology.h"
#include "envsim/external_spec.h"
#include "idl/base/log.h"
#include "idl/base/main_runner.h"
#include "idl/base/signals.h"
#include "idl/dds/endpoints.h"
#include "idl/dds/flags.h"
#include "idl/dds/reader.h"
#include "idl/dds/shm_ports.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
#include "learner/train/metrics.h"
#include "learner/train/progress.h"
#include "learner/train/train_command.h"

namespace {

using Clock = std::chrono::steady_clock;
using col::launch::ChildSpec;
using col::launch::LaunchContext;
using col::launch::LaunchOptions;
using col::launch::Topology;

// Why the run stops when `e` (the learner or the replay) failed for good, with
// the failure the child printed, so the user needs no log to see it.
std::string FailureReason(const col::launch::Supervisor::Exit& e) {
  const std::string how = e.signal != 0 ? fmt::format("killed by signal {}", e.signal)
                                        : fmt::format("exit {}", e.exit_code);
  if (e.last_error.empty()) return fmt::format("{} failed ({}; see its log)", e.name, how);
  return fmt::format("{} failed ({}): {}", e.name, how, e.last_error);
}

std::string SelfDir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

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

// Checks the binaries, resolves the DDS domain and, with --discovery-server,
// renders its profile into OUT/dds/; creates OUT/logs and OUT/checkpoints.
// `profile_flags_given`: --dds-profile or --dds-profile-file was on the command line.
col::Result<LaunchContext> Prepare(const col::learner::TrainConfig& train, LaunchOptions& o,
                                   col::dds::ParticipantConfig& dds, bool profile_flags_given) {
  if (o.bin_dir.empty()) o.bin_dir = SelfDir();
  for (const char* b : {"col-replay", "col-learner", "col-actor"}) {
    if (!std::filesystem::exists(o.bin_dir + "/" + b)) {
      return col::InvalidArgument(o.bin_dir + "/" + b +
                                  " not found (build first, or pass --bin-dir)");
    }
  }
  COL_ASSIGN_OR_RETURN(dds.domain_id, col::dds::ResolveDomainId(dds));
  const std::string& out = train.out;
  for (const char* sub : {"/logs", "/checkpoints"}) {
    std::error_code ec;
    std::filesystem::create_directories(out + sub, ec);
    if (ec) return col::InvalidArgument("--out: cannot create " + out + sub + ": " + ec.message());
  }
  LaunchContext ctx;
  if (!o.discovery_server.empty()) {
    if (profile_flags_given) {
      return col::InvalidArgument(
          "--discovery-server renders its own profile; drop --dds-profile and "
          "--dds-profile-file");
    }
    COL_ASSIGN_OR_RETURN(auto addr, col::launch::ParseDiscoveryServerAddress(o.discovery_server));
    COL_ASSIGN_OR_RETURN(auto files,
                         col::launch::FindDiscoveryServerFiles(o.bin_dir, COL_SOURCE_DIR));
    std::error_code ec;
    std::filesystem::create_directories(out + "/dds", ec);
    if (ec) return col::InvalidArgument("--out: cannot create " + out + "/dds: " + ec.message());
    const std::string profile_path = out + "/dds/discovery-server.xml";
    COL_RETURN_IF_ERROR(col::launch::RenderDiscoveryServerProfile(files, addr, profile_path));
    dds.profile = "discovery-server";
    dds.profile_file = profile_path;
    ctx.discovery_server = col::launch::DiscoveryServerChild(files, addr, profile_path,
                                                             out + "/logs/discovery-server.log");
  }
  ctx.bin_dir = o.bin_dir;
  ctx.dds_domain = dds.domain_id;
  ctx.dds_profile = dds.profile;
  ctx.dds_profile_file = dds.profile_file;
  return ctx;
}

// Every child's credentials folder exists under `root` ("" = no security).
col::Status CheckCredentials(const std::string& root, const LaunchOptions& o) {
  if (root.empty()) return col::Status::Ok();
  std::vector<std::string> ids = {"launcher", "replay", "learner"};
  for (int i = 0; i < o.actors; ++i) ids.push_back(fmt::format("actor-{}", i));
  for (int j = 0; j < o.evaluators; ++j) ids.push_back(fmt::format("evaluator-{}", j));
  for (const std::string& id : ids) {
    if (!std::filesystem::is_regular_file(root + "/" + id + "/cert.pem")) {
      return col::InvalidArgument(
          fmt::format("--security {}: no identity {} ({}/{}/cert.pem); make it with "
                      "deploy/security/make-credentials.sh --actors {} --evaluators {} {}",
                      root, id, root, id, o.actors, o.evaluators, root));
    }
  }
  return col::Status::Ok();
}

// Starts the children, shows the progress line until the learner is done, the
// time limit or a stop signal, then stops everything in order and draws the
// figure. Ok when the run ended in order; an error when col-learner or
// col-replay failed, or the supervisor or DDS could not start.
// col-launch's participant on the run's domain: the progress view and the
// commands to the children (their --control-from is its GUID prefix).
col::Result<std::unique_ptr<col::dds::Participant>> LauncherParticipant(
    const col::dds::ParticipantConfig& dds) {
  col::dds::ParticipantConfig view_dds = dds;
  view_dds.name = "col-launch";
  return col::dds::Participant::Create(view_dds);
}

// Tells every child to stop (CONTROL_SHUTDOWN to all): the children obey only
// the launcher, not the learner's own end-of-budget broadcast.
void SendShutdown(col::dds::Writer<col::Control>& control) {
  col::Control k;
  k.set_command(col::CONTROL_SHUTDOWN);
  k.set_sender("col-launch");
  k.set_sequence(1);
  if (col::Status s = control.Write(k); !s.ok()) {
    spdlog::warn("shutdown not sent: {}", s.ToString());
    return;
  }
  (void)control.WaitForAcknowledgments(std::chrono::seconds(2));
}

col::Status Supervise(const col::learner::TrainConfig& train, const LaunchOptions& o,
                      const Topology& topology, const col::dds::ParticipantConfig& dds,
                      std::unique_ptr<col::dds::Participant> participant) {
  const std::string& out = train.out;
  col::launch::Supervisor sup({"COL_DDS_DOMAIN=" + std::to_string(dds.domain_id)});
  const std::atomic<bool>& stop = col::InstallStopSignals();
  std::optional<col::dds::Reader<col::Stats>> stats_reader;
  std::optional<col::dds::Reader<col::EpisodeSummary>> episode_reader;
  std::optional<col::dds::Writer<col::Control>> control;
  if (!col::dds::Open(*participant, col::dds::kStats, &stats_reader).ok() ||
      !col::dds::Open(*participant, col::dds::kEpisodes, &episode_reader).ok()) {
    return col::Unavailable("cannot subscribe to col/stats or col/episodes");
  }
  COL_RETURN_IF_ERROR(col::dds::Open(*participant, col::dds::kControl, &control));
  for (const ChildSpec& s : topology.children) COL_RETURN_IF_ERROR(sup.Start(s));
  spdlog::info("run folder {}, DDS domain {}, profile {}, {} actors, {} evaluators{}{}", out,
               dds.domain_id, dds.profile, o.actors, o.evaluators,
               !o.discovery_server.empty() ? ", Discovery Server " + o.discovery_server : "",
               !dds.security_dir.empty() ? ", DDS Security" : "");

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
        reason = rc == 0 ? "learner finished its budget" : FailureReason(e);
      } else if (e.name == "col-replay") {
        // Exit 0: the learner's CONTROL_SHUTDOWN at the end of the budget reached
        // the replay first; the learner follows.
        if (e.exit_code != 0 || e.signal != 0) {
          rc = 1;
          reason = FailureReason(e);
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
  // A child that fails on its way out is not started again.
  sup.DisableRestarts();
  if (learner_done) {
    SendShutdown(*control);
    const auto until = Clock::now() + std::chrono::seconds(10);
    while (!sup.RunningNames().empty() && Clock::now() < until) {
      sup.Poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  sup.Stop(topology.actor_names, grace);
  sup.Stop({"col-learner"}, std::chrono::milliseconds(30000));
  sup.Stop({"col-replay"}, std::chrono::milliseconds(30000));
  // Last: the others need it to the end to see each other's shutdown.
  sup.Stop({"discovery-server"}, std::chrono::milliseconds(5000));
  stats_reader.reset();
  episode_reader.reset();
  control.reset();
  participant.reset();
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
      "  checkpoints: %s/checkpoints/\n  logs:        %s/logs/\n",
      reason.c_str(), out.c_str(), out.c_str(), out.c_str(), out.c_str());
  // Only a figure that was drawn (not with --no-plot, or before any metrics row).
  if (std::filesystem::exists(out + "/figure.png")) {
    std::printf("  figure:      %s/figure.png\n", out.c_str());
  }
  std::fflush(stdout);
  if (rc != 0) return col::Internal(reason);
  return col::Status::Ok();
}

// col-launch --clean: the stale ports of `domain` (negative: of every domain).
col::Status Clean(int domain) {
  const std::vector<std::string> removed = col::dds::RemoveStaleShmPorts(domain);
  const std::string which = domain < 0 ? "any DDS domain" : "DDS domain " + std::to_string(domain);
  std::printf("col-launch --clean: removed %zu stale shared-memory port(s) of %s\n", removed.size(),
              which.c_str());
  for (const std::string& name : removed) std::printf("  /dev/shm/%s\n", name.c_str());
  std::fflush(stdout);
  return col::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"col-launch: runs col-replay, col-learner, actors and evaluators on this machine"};
  col::learner::TrainConfig train;
  col::learner::TrainFlags flags(&app, &train);
  LaunchOptions o;
  col::dds::ParticipantConfig dds;
  dds.domain_id = 1 + static_cast<int>(::getpid() % 200);  // private per run unless given
  app.add_option("--actors", o.actors,
                 "Rollout actor processes (0: actors join from outside, e.g. col.RemoteActor)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  app.add_option("--evaluators", o.evaluators, "Evaluator processes")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();
  app.add_option("--max-seconds", o.max_seconds, "Stop in order after this long (0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--bin-dir", o.bin_dir, "Folder of the col binaries (default: col-launch's own)");
  app.add_option("--replay-checkpoint-seconds", o.replay_checkpoint_seconds,
                 "Replay checkpoint period (a killed replay comes back from its newest)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--learner-checkpoint-seconds", o.learner_checkpoint_seconds,
                 "Learner checkpoint period in the RL phase (a killed learner comes back from "
                 "its newest)")
      ->check(CLI::PositiveNumber)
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
  bool clean = false;
  app.add_flag("--clean", clean,
               "Remove the shared-memory files that killed DDS processes left in /dev/shm (of "
               "--dds-domain if given, else of every domain; files of live processes are kept) "
               "and exit. A run does this for its own domain at start");
  col::dds::AddDdsFlags(app, &dds);
  app.get_option("--security")
      ->description(
          "DDS Security: the folder deploy/security/make-credentials.sh made; col-launch uses "
          "its launcher/ identity and gives each child its own (docs/security.md)");
  return col::RunMain("col-launch", app, argc, argv, [&]() -> col::Status {
    o.plot = !no_plot;
    COL_RETURN_IF_ERROR(col::SetupLogging("col-launch", flags.log_level()));
    if (clean) {
      int domain = -1;
      if (app.count("--dds-domain") > 0) {
        COL_ASSIGN_OR_RETURN(domain, col::dds::ResolveDomainId(dds));
      }
      return Clean(domain);
    }
    COL_RETURN_IF_ERROR(col::FlagValueError(flags.Resolve()).WithContext("config refused"));
    if (col::envsim::IsExternalEnvName(train.env) && (o.actors > 0 || o.evaluators > 0)) {
      return col::InvalidArgument(
          "--env " + train.env +
          " is external: it steps outside col, so its actors join from Python (col.RemoteActor); "
          "give --actors 0 --evaluators 0");
    }
    const bool profile_flags =
        app.count("--dds-profile") > 0 || app.count("--dds-profile-file") > 0;
    // --security names the folder of every role's credentials; col-launch's own is launcher/.
    const std::string security_root = dds.security_dir;
    if (!security_root.empty()) dds.security_dir = security_root + "/launcher";
    COL_ASSIGN_OR_RETURN(LaunchContext ctx, Prepare(train, o, dds, profile_flags));
    ctx.security_root = security_root;
    COL_RETURN_IF_ERROR(CheckCredentials(security_root, o));
    ctx.config_path = train.out + "/config.toml";
    ctx.log_level = flags.log_level();
    {
      std::ofstream f(ctx.config_path);
      f << flags.ToToml();
    }
    // A col-launch killed with SIGKILL leaves its own ports (its children, told by
    // PR_SET_PDEATHSIG, end cleanly): remove what the last run on this domain left.
    if (const auto stale = col::dds::RemoveStaleShmPorts(dds.domain_id); !stale.empty()) {
      spdlog::info("removed {} stale shared-memory port(s) of DDS domain {} (a killed run's)",
                   stale.size(), dds.domain_id);
    }
    COL_ASSIGN_OR_RETURN(auto participant, LauncherParticipant(dds));
    ctx.launcher_guid = participant->guid_prefix();
    return Supervise(train, o, col::launch::BuildTopology(train, o, ctx), dds,
                     std::move(participant));
  });
}
