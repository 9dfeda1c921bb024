// Taking over a live actor, end to end: col-launch runs a short CoL run
// (col-replay, col-learner, 2 actors, 1 evaluator) on a private DDS domain on
// loopback, and col-pilot processes join it as more participants:
//   - pilot A takes over actor 0 for exactly K steps with the scripted stand-in
//     (the heuristic expert on the streamed observations) and gives it back;
//   - pilot B asks for actor 0 while A holds it and is refused, naming A;
//   - pilot C asks for an actor that does not exist and gets the list (exit 2);
//   - pilot D takes actor 1 and is killed (SIGKILL): after the pilot timeout
//     actor 1 is back on its policy.
// The test observes the wire (col/transitions, col/demonstrations,
// col/actor_live, col/episodes, col/stats) and checks that the replay's expert
// buffer grew by exactly the pilots' steps (K from actor 0), that actor 0 went
// back to its policy, that no step was lost or duplicated (per finished
// episode of actor 0, its agent chunks and its pilot segments cover every step
// exactly once; agent + pilot steps = its env steps), that metrics.csv counts
// the interventions, and that the run finished and left nothing behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/proto/pilot.pb.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
#include "tests/dds/domain_lease.h"
#include "tests/integration/launch_util.h"

namespace col {
namespace {

using integration::ChildProcess;
using integration::NumberAfter;
using integration::ProcessesMentioning;
using integration::ReadFile;
using integration::RemoveUnusedPortsOfDomain;
using integration::ShmFilesOfDomain;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

using integration::kSanitized;
constexpr int kBatchSize = kSanitized ? 128 : 256;
constexpr int kPretrainSteps = 400;
// Pilot A's hold: long enough (6 s at 50 steps/s) for pilot B to start and be refused.
constexpr int kHoldSteps = 300;
constexpr seconds kRunDeadline{kSanitized ? 480 : 300};
// The run must outlast the pilots' scenario (A's hold, B refused, D's hold and kill, actor 1
// back): on a quiet machine a Release run of 20,000 steps ended in 13 s, before D had held
// actor 1 for its 20 steps. Under ASan the learner paces the actors ~10x slower.
constexpr const char* kEnvSteps = kSanitized ? "20000" : "60000";

class InterveneTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ =
        (std::filesystem::temp_directory_path() / ("col-intervene." + std::to_string(::getpid())))
            .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    demos_ = dir_ + "/demos.pb";
    const Status demos = integration::WriteHeuristicDemos(demos_, 3);
    ASSERT_TRUE(demos.ok()) << demos.ToString();
    for (const auto& f : ShmFilesOfDomain(domain_)) shm_before_.insert(f);
    dds::ParticipantConfig pc;
    pc.domain_id = domain_;
    pc.name = "intervene-test-observer";
    auto p = dds::Participant::Create(pc);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    observer_ = std::move(*p);
  }
  void TearDown() override {
    observer_.reset();
    RemoveUnusedPortsOfDomain(domain_, shm_before_);
    if (!HasFailure()) std::filesystem::remove_all(dir_);  // the logs of a failed run stay
  }
  std::vector<std::string> Env() const { return {"COL_DDS_DOMAIN=" + std::to_string(domain_)}; }
  // col-pilot intervene on the test's domain, its output in DIR/<name>.log.
  std::unique_ptr<ChildProcess> Pilot(const std::string& name, std::vector<std::string> args) {
    std::vector<std::string> a = {
        "intervene",      "--name", name, "--dds-domain", std::to_string(domain_),
        "--wait-seconds", "150"};
    a.insert(a.end(), args.begin(), args.end());
    return std::make_unique<ChildProcess>(COL_PILOT_BIN, a, Log(name), Env());
  }
  std::string Log(const std::string& name) const { return dir_ + "/" + name + ".log"; }

  int domain_ = 0;
  std::string dir_, demos_;
  std::unique_ptr<dds::Participant> observer_;
  std::set<std::string> shm_before_;
};

// Steps of one episode and how often each was sent.
using Coverage = std::map<std::pair<uint64_t, uint64_t>, std::vector<int>>;  // (incarnation, ep)
void Cover(Coverage& c, uint64_t incarnation, uint64_t episode, uint32_t first, uint32_t n) {
  auto& v = c[{incarnation, episode}];
  if (v.size() < first + n) v.resize(first + n, 0);
  for (uint32_t k = first; k < first + n; ++k) ++v[k];
}

TEST_F(InterveneTest, APilotTakesOverActor0ForKStepsAndGivesItBack) {
  auto chunks = dds::Reader<TransitionChunk>::Create(*observer_, dds::kTransitions);
  auto demos = dds::Reader<Demonstration>::Create(*observer_, dds::kDemonstrations);
  auto live = dds::Reader<ActorLive>::Create(*observer_, dds::kActorLive);
  auto episodes = dds::Reader<EpisodeSummary>::Create(*observer_, dds::kEpisodes);
  auto stats = dds::Reader<Stats>::Create(*observer_, dds::kStats);
  ASSERT_TRUE(chunks.ok() && demos.ok() && live.ok() && episodes.ok() && stats.ok());

  const std::string out = dir_ + "/run";
  std::vector<std::string> args = {"--config",
                                   std::string(COL_CONFIG_DIR) + "/col-lunar-dense.toml",
                                   "--demos",
                                   demos_,
                                   "--out",
                                   out,
                                   "--pretrain-steps",
                                   std::to_string(kPretrainSteps),
                                   "--env-steps",
                                   kEnvSteps,
                                   "--eval-every",
                                   "4000",
                                   "--eval-episodes",
                                   "2",
                                   "--min-replay-size",
                                   "500",
                                   "--batch-size",
                                   std::to_string(kBatchSize),
                                   "--actors",
                                   "2",
                                   "--evaluators",
                                   "1",
                                   "--stats-seconds",
                                   "0.2",
                                   "--dds-domain",
                                   std::to_string(domain_),
                                   "--progress-seconds",
                                   "5",
                                   "--no-plot"};
  for (const char* flag : {"--actor-hidden", "--critic-hidden"}) {
    args.insert(args.end(), {flag, "64", "64"});
  }
  ChildProcess launch(COL_LAUNCH_BIN, args, dir_ + "/launch.log", Env());
  ASSERT_GT(launch.pid(), 0);
  auto a = Pilot("pilot-a", {"--actor", "0", "--take-after-steps", "20", "--hold-steps",
                             std::to_string(kHoldSteps), "--watch-after-steps", "30"});
  auto c = Pilot("pilot-c", {"--actor", "7"});
  std::unique_ptr<ChildProcess> b, d;

  std::vector<TransitionChunk> actor0_chunks;
  std::set<std::pair<uint64_t, uint64_t>> chunk_keys;  // (incarnation, sequence): retransmits once
  std::vector<Demonstration> segments;
  std::vector<EpisodeSummary> actor0_episodes;
  std::vector<LiveStep> actor0_live;
  ReplayStats first_replay, last_replay;
  bool have_replay = false, d_killed = false, actor1_back = false;
  Clock::time_point d_killed_at;
  uint32_t actor1_pilot_steps_seen = 0;
  const auto until = Clock::now() + kRunDeadline;
  while (launch.running() && Clock::now() < until) {
    auto got = chunks->WaitTake(milliseconds(20));
    ASSERT_TRUE(got.ok());
    for (TransitionChunk& ch : *got) {
      if (ch.actor_id() != 0) continue;
      if (!chunk_keys.insert({ch.incarnation(), ch.sequence()}).second) continue;
      actor0_chunks.push_back(std::move(ch));
    }
    auto ds = demos->Take();
    ASSERT_TRUE(ds.ok());
    for (Demonstration& dm : *ds) segments.push_back(std::move(dm));
    auto es = episodes->Take();
    ASSERT_TRUE(es.ok());
    for (EpisodeSummary& e : *es) {
      if (e.actor_id() == 0 && !e.evaluation()) actor0_episodes.push_back(std::move(e));
    }
    auto ss = stats->Take();
    ASSERT_TRUE(ss.ok());
    for (const Stats& s : *ss) {
      // After pilot D was killed: actor 1 reports nobody holding or watching it.
      if (s.has_actor() && s.actor().actor_id() == 1 && d_killed && s.actor().pilotable() &&
          s.actor().pilot_holder().empty() && s.actor().pilot_watchers() == 0) {
        actor1_back = true;
      }
      if (!s.has_replay()) continue;
      if (!have_replay) first_replay = s.replay();
      have_replay = true;
      last_replay = s.replay();
    }
    auto ls = live->Take();
    ASSERT_TRUE(ls.ok());
    for (const ActorLive& m : *ls) {
      if (m.actor_id() == 0 && m.has_step()) {
        actor0_live.push_back(m.step());
        // Pilot A holds actor 0: pilot B asks for it too.
        if (!b && m.step().pilot() == "pilot-a") {
          b = Pilot("pilot-b", {"--actor", "0", "--take-after-steps", "1", "--hold-steps", "10"});
        }
      }
      if (m.actor_id() == 1 && m.has_step()) {
        if (m.step().pilot() == "pilot-d") ++actor1_pilot_steps_seen;
      }
    }
    // Pilot A done: pilot D takes actor 1 and never gives it back; it is killed.
    if (!d && !a->running()) {
      d = Pilot("pilot-d", {"--actor", "1", "--take-after-steps", "5", "--hold-steps", "0"});
    }
    if (d && !d_killed && actor1_pilot_steps_seen >= 20) {
      ASSERT_EQ(::kill(d->pid(), SIGKILL), 0);
      d_killed = true;
      d_killed_at = Clock::now();
    }
  }
  const auto run_ended = Clock::now();
  ASSERT_EQ(launch.Wait(seconds(60)), 0) << ReadFile(dir_ + "/launch.log");
  ASSERT_EQ(a->Wait(seconds(30)), 0) << ReadFile(Log("pilot-a"));
  const std::string log_a = ReadFile(Log("pilot-a"));
  const std::string log_actor0 = ReadFile(out + "/logs/col-actor-0.log");
  const std::string log_actor1 = ReadFile(out + "/logs/col-actor-1.log");

  // Pilot C named an actor that is not there: a usage error listing the actors.
  ASSERT_TRUE(c);
  EXPECT_EQ(c->Wait(seconds(30)), 2) << ReadFile(Log("pilot-c"));
  const std::string log_c = ReadFile(Log("pilot-c"));
  EXPECT_NE(log_c.find("no actor 7 on DDS domain"), std::string::npos) << log_c;
  EXPECT_NE(log_c.find("to fly: 0"), std::string::npos) << log_c;  // "0 (held by pilot-a)" too
  EXPECT_NE(log_c.find("1000 (evaluator)"), std::string::npos) << log_c;

  // Pilot B was refused while A held actor 0, and was told who holds it.
  ASSERT_TRUE(b) << "pilot A never held actor 0";
  EXPECT_EQ(b->Wait(seconds(30)), 1) << ReadFile(Log("pilot-b"));
  const std::string log_b = ReadFile(Log("pilot-b"));
  EXPECT_NE(log_b.find("col-actor/0 is held by pilot pilot-a"), std::string::npos) << log_b;

  // Pilot A drove exactly K steps of actor 0 (the actor gave control back at
  // K), then actor 0 went back to its policy.
  EXPECT_NE(log_a.find("drove " + std::to_string(kHoldSteps) + " steps"), std::string::npos)
      << log_a;
  EXPECT_NE(log_actor0.find("control back to the policy after " + std::to_string(kHoldSteps) +
                            " pilot steps"),
            std::string::npos)
      << log_actor0;
  int pilot_run = 0, runs = 0, policy_after = 0;
  Controller prev = CONTROLLER_UNSPECIFIED;
  for (const LiveStep& s : actor0_live) {
    if (s.controller() == CONTROLLER_PILOT) {
      EXPECT_EQ(s.pilot(), "pilot-a");
      ++pilot_run;
      if (prev != CONTROLLER_PILOT) ++runs;
    } else if (pilot_run > 0) {
      ++policy_after;
    }
    prev = s.controller();
  }
  EXPECT_EQ(runs, 1) << "one takeover of actor 0";
  EXPECT_EQ(pilot_run, kHoldSteps);
  EXPECT_GE(policy_after, 10) << "actor 0 went back to its policy while still watched";

  // Pilot D fell silent (killed): actor 1 went back to its policy after the timeout.
  EXPECT_TRUE(d_killed) << "pilot D never held actor 1";
  // Its stats say so too, when the run lasted the pilot timeout (500 ms) and a few stats
  // periods (0.2 s) past the kill: unwatched, actor 1 steps at full speed and can reach the
  // budget sooner (then the actor's own log line below is the evidence).
  if (run_ended - d_killed_at > milliseconds(1500)) {
    EXPECT_TRUE(actor1_back);
  }
  EXPECT_NE(log_actor1.find("no command or heartbeat from the pilot for"), std::string::npos)
      << log_actor1;

  // The expert buffer grew by exactly the pilots' steps: K from actor 0, the
  // rest from actor 1 (pilot D); every segment the actors sent was accepted.
  uint64_t from0 = 0, from1 = 0;
  Coverage coverage;
  for (const Demonstration& dm : segments) {
    (dm.actor_id() == 0 ? from0 : from1) += dm.episode().num_steps();
    if (dm.actor_id() == 0) {
      EXPECT_EQ(dm.source(), "human:pilot-a");
      Cover(coverage, dm.incarnation(), dm.episode_id(), dm.first_step(), dm.episode().num_steps());
    } else {
      EXPECT_EQ(dm.source(), "human:pilot-d");
    }
  }
  EXPECT_EQ(from0, static_cast<uint64_t>(kHoldSteps));
  EXPECT_GE(from1, 20u);
  ASSERT_TRUE(have_replay);
  // The first stats the test sees may come after a pilot segment went in (a loaded
  // machine): the demo file's part of the expert buffer is what was there before any.
  EXPECT_LE(first_replay.expert_inserts_runtime(), from0 + from1);
  EXPECT_EQ(last_replay.expert_inserts_runtime(), from0 + from1);
  EXPECT_EQ(last_replay.expert_size(),
            first_replay.expert_size() - first_replay.expert_inserts_runtime() + from0 + from1);
  EXPECT_TRUE(last_replay.rejected().empty()) << last_replay.ShortDebugString();
  const std::string replay_log = ReadFile(out + "/logs/col-replay.log");
  EXPECT_NE(replay_log.find("demonstration from 'human:pilot-a' added"), std::string::npos);

  // No step of actor 0 lost or duplicated: per finished episode its agent
  // chunks and pilot segments cover every step exactly once, and agent + pilot
  // steps = its env steps.
  uint64_t agent0 = 0;
  for (const TransitionChunk& ch : actor0_chunks) {
    agent0 += ch.num_steps();
    Cover(coverage, ch.incarnation(), ch.episode_id(), ch.first_step(), ch.num_steps());
  }
  ASSERT_FALSE(actor0_episodes.empty());
  // The observer saw every chunk of actor 0 (sequences 0..n-1), or the coverage
  // below cannot be judged.
  std::vector<uint64_t> missing;
  for (uint64_t q = 0; q < actor0_chunks.size(); ++q) {
    if (!chunk_keys.count({actor0_chunks.front().incarnation(), q})) missing.push_back(q);
  }
  ASSERT_EQ(missing, std::vector<uint64_t>{}) << "chunks of actor 0 the observer did not get";
  uint64_t summed_intervention_steps = 0;
  int with_pilot = 0;
  const uint64_t incarnation = actor0_chunks.front().incarnation();
  for (const EpisodeSummary& e : actor0_episodes) {
    SCOPED_TRACE("actor 0 episode " + std::to_string(e.episode_id()));
    const auto& v = coverage[{incarnation, e.episode_id()}];
    ASSERT_EQ(v.size(), e.length());
    for (size_t k = 0; k < v.size(); ++k) ASSERT_EQ(v[k], 1) << "step " << k;
    summed_intervention_steps += e.intervention_steps();
    with_pilot += e.intervention_steps() > 0;
  }
  EXPECT_EQ(summed_intervention_steps, static_cast<uint64_t>(kHoldSteps))
      << "the episodes pilot A flew in finished before the run did";
  EXPECT_GE(with_pilot, 1);
  const long long env_steps0 = NumberAfter(log_actor0, "col-actor/0 stopping after ");
  ASSERT_GT(env_steps0, 0) << log_actor0;
  EXPECT_EQ(agent0 + from0, static_cast<uint64_t>(env_steps0));
  EXPECT_NE(log_actor0.find("sent " + std::to_string(agent0) + " steps to the agent buffer and " +
                            std::to_string(kHoldSteps) + " pilot steps to the expert buffer"),
            std::string::npos)
      << log_actor0;

  // metrics.csv counts the interventions (cumulative columns; the last row has them all).
  std::istringstream metrics(ReadFile(out + "/metrics.csv"));
  std::string header, row, last;
  std::getline(metrics, header);
  EXPECT_NE(header.find(",interventions,intervention_steps"), std::string::npos) << header;
  while (std::getline(metrics, row)) last = row;
  // By name: columns are added at the end as col grows.
  auto cells = [](const std::string& line) {
    std::vector<std::string> split;
    std::istringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) split.push_back(cell);
    if (!line.empty() && line.back() == ',') split.emplace_back();
    return split;
  };
  const std::vector<std::string> names = cells(header), values = cells(last);
  const auto at = std::find(names.begin(), names.end(), "intervention_steps");
  ASSERT_NE(at, names.end()) << header;
  const auto column = static_cast<size_t>(at - names.begin());
  ASSERT_LT(column, values.size()) << last;
  const uint64_t metric_steps = std::stoull(values[column]);
  EXPECT_GE(metric_steps, static_cast<uint64_t>(kHoldSteps));
  EXPECT_LE(metric_steps, from0 + from1);

  // The run finished and left nothing behind.
  EXPECT_NE(ReadFile(dir_ + "/launch.log").find("learner finished its budget"), std::string::npos);
  EXPECT_TRUE(ProcessesMentioning(out).empty());
  chunks = Status(Cancelled("done"));
  demos = Status(Cancelled("done"));
  live = Status(Cancelled("done"));
  episodes = Status(Cancelled("done"));
  stats = Status(Cancelled("done"));
  observer_.reset();
  // Pilot D (SIGKILL) keeps references to the ports of the peers it wrote to.
  RemoveUnusedPortsOfDomain(domain_, shm_before_);
  std::vector<std::string> left;
  for (const auto& f : ShmFilesOfDomain(domain_)) {
    if (!shm_before_.count(f)) left.push_back(f);
  }
  EXPECT_EQ(left, std::vector<std::string>{});
}

}  // namespace
}  // namespace col
