// netns_monitor: a passive observer for the netns integration test. It joins a
// col DDS domain like any col process and prints one line per event on stdout
// (t = Unix time in seconds, so a test can relate lines to what it did when):
//   t=SECONDS stats replay inserts_total=N agent_size=N rejected=N
//   t=SECONDS stats learner step=N phase=P weights_version=V updates_per_s=R weights_held=N ...
//   t=SECONDS stats actor id=I env_steps=N chunks_sent=N weights_received=N policy_version=V ...
//   t=SECONDS chunks actor=I chunks=N steps=N      (col/transitions seen here, once a second)
//   t=SECONDS stats other source=NAME              (another monitor's --announce)
// Run in the replay's namespace, the "chunks" lines prove an actor host's
// transitions cross the bridge to the replay host. With --check it only creates
// the participant and its readers from the given profile and exits (0 = the
// profile loads in Fast DDS), which the deploy consistency check uses. With
// --announce NAME it also publishes an empty Stats from NAME twice a second, so
// two monitors in different namespaces show that discovery works between them.
// Single-threaded: main owns the participant and both readers.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <optional>
#include <string>

#include "idl/base/log.h"
#include "idl/base/signals.h"
#include "idl/dds/flags.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"

namespace {

using Clock = std::chrono::steady_clock;

struct MonitorConfig {
  col::dds::ParticipantConfig dds;  // domain and profile to join with
  double seconds = 0;               // stop after this long (0: at SIGTERM/SIGINT)
  bool check = false;               // create the entities and exit
  bool transitions = true;          // also read col/transitions (per-actor chunk counts)
  std::string announce;             // publish an empty Stats from this source ("": don't)
};

struct ChunkCount {
  uint64_t chunks = 0;
  uint64_t steps = 0;
  bool changed = false;
};

void PrintStats(double t, const col::Stats& s) {
  if (s.has_replay()) {
    uint64_t rejected = 0;
    for (const auto& [reason, n] : s.replay().rejected()) rejected += n;
    std::printf(
        "t=%.2f stats replay inserts_total=%llu agent_size=%llu rejected=%llu inserts_per_s=%.1f\n",
        t, static_cast<unsigned long long>(s.replay().inserts_total()),
        static_cast<unsigned long long>(s.replay().agent_size()),
        static_cast<unsigned long long>(rejected), s.replay().inserts_per_s());
  } else if (s.has_learner()) {
    std::printf(
        "t=%.2f stats learner step=%llu phase=%s weights_version=%llu updates_per_s=%.1f "
        "weights_held=%llu weights_hold_timeouts=%llu\n",
        t, static_cast<unsigned long long>(s.learner().step()), s.learner().phase().c_str(),
        static_cast<unsigned long long>(s.learner().weights_version()), s.learner().updates_per_s(),
        static_cast<unsigned long long>(s.learner().weights_held()),
        static_cast<unsigned long long>(s.learner().weights_hold_timeouts()));
  } else if (s.has_actor()) {
    const col::ActorStats& a = s.actor();
    std::printf(
        "t=%.2f stats actor id=%u env_steps=%llu chunks_sent=%llu weights_received=%llu "
        "policy_version=%llu evaluator=%d weights_latency_ms=%.2f weights_latency_p50_ms=%.2f "
        "env_steps_per_s=%.1f\n",
        t, a.actor_id(), static_cast<unsigned long long>(a.env_steps()),
        static_cast<unsigned long long>(a.chunks_sent()),
        static_cast<unsigned long long>(a.weights_received()),
        static_cast<unsigned long long>(a.policy_version()), a.evaluator() ? 1 : 0,
        a.weights_latency_ms(), a.weights_latency_p50_ms(), a.env_steps_per_s());
  } else {
    std::printf("t=%.2f stats other source=%s\n", t, s.source().c_str());
  }
}

col::Status Run(const MonitorConfig& c, const std::atomic<bool>& stop) {
  col::dds::ParticipantConfig dds = c.dds;
  dds.name = "netns-monitor";
  COL_ASSIGN_OR_RETURN(auto participant, col::dds::Participant::Create(dds));
  COL_ASSIGN_OR_RETURN(auto stats,
                       col::dds::Reader<col::Stats>::Create(*participant, col::dds::kStats));
  std::optional<col::dds::Reader<col::TransitionChunk>> chunks;
  if (c.transitions) {
    COL_ASSIGN_OR_RETURN(chunks, col::dds::Reader<col::TransitionChunk>::Create(
                                     *participant, col::dds::kTransitions));
  }
  std::optional<col::dds::Writer<col::Stats>> announcer;
  if (!c.announce.empty()) {
    COL_ASSIGN_OR_RETURN(announcer,
                         col::dds::Writer<col::Stats>::Create(*participant, col::dds::kStats));
  }
  if (c.check) {
    std::printf("ok profile '%s' of %s, domain %d\n", dds.profile.c_str(),
                participant->profile_file().c_str(), participant->domain_id());
    return col::Status::Ok();
  }
  const auto start = Clock::now();
  auto last_chunk_print = start;
  auto last_announce = start - std::chrono::seconds(1);
  std::map<uint32_t, ChunkCount> counts;  // actor id -> chunks seen
  while (!stop.load()) {
    if (c.seconds > 0 && Clock::now() - start >= std::chrono::duration<double>(c.seconds)) break;
    const double t =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    COL_ASSIGN_OR_RETURN(auto got, stats.WaitTake(std::chrono::milliseconds(50)));
    for (const col::Stats& s : got) PrintStats(t, s);
    if (chunks.has_value()) {
      COL_ASSIGN_OR_RETURN(auto batch, chunks->Take());
      for (const col::TransitionChunk& ch : batch) {
        ChunkCount& n = counts[ch.actor_id()];
        ++n.chunks;
        n.steps += ch.num_steps();
        n.changed = true;
      }
    }
    if (announcer.has_value() && Clock::now() - last_announce >= std::chrono::milliseconds(500)) {
      last_announce = Clock::now();
      col::Stats hello;
      hello.set_source(c.announce);
      if (auto st = announcer->Write(hello); !st.ok()) spdlog::warn("{}", st.ToString());
    }
    if (Clock::now() - last_chunk_print >= std::chrono::seconds(1)) {
      last_chunk_print = Clock::now();
      for (auto& [id, n] : counts) {
        if (!n.changed) continue;
        n.changed = false;
        std::printf("t=%.2f chunks actor=%u chunks=%llu steps=%llu\n", t, id,
                    static_cast<unsigned long long>(n.chunks),
                    static_cast<unsigned long long>(n.steps));
      }
    }
    std::fflush(stdout);
  }
  return col::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"netns_monitor: prints col/stats and per-actor col/transitions counts"};
  MonitorConfig c;
  std::string log_level = "warn";
  app.add_option("--seconds", c.seconds, "Stop after this long (0: at SIGTERM)")
      ->capture_default_str();
  app.add_option("--announce", c.announce, "Publish an empty Stats from this source name");
  app.add_flag("--check", c.check, "Create the participant and readers, then exit");
  bool no_transitions = false;
  app.add_flag("--no-transitions", no_transitions, "Do not read col/transitions");
  app.add_option("--log-level", log_level, std::string("Log level: ") + col::LogLevelNames())
      ->capture_default_str();
  col::dds::AddDdsFlags(app, &c.dds);
  CLI11_PARSE(app, argc, argv);
  c.transitions = !no_transitions;
  if (auto s = col::SetupLogging("netns-monitor", log_level); !s.ok()) {
    std::fprintf(stderr, "netns_monitor: %s\n", s.ToString().c_str());
    return 2;
  }
  const std::atomic<bool>& stop = col::InstallStopSignals();
  if (auto s = Run(c, stop); !s.ok()) {
    spdlog::error("{}", s.ToString());
    return 1;
  }
  return 0;
}
