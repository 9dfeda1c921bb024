// The distributed topology end to end: col-launch brings up col-replay,
// col-learner, 2 actors and 1 evaluator as real processes on a private DDS
// domain on loopback, for a short CoL run on LunarLander. The test joins the
// domain as an observer and checks what crosses the wire: every RL batch holds
// the exact 25/75 ratio, weight versions advance at the actors, evaluation
// episodes are recorded; shutdown leaves no process and no shared-memory file
// of the domain. A second run kills an actor with SIGKILL mid-run; a third
// checks that a late-joining subscriber gets the current weights at once; a
// fourth trains DAPG on-policy over the same topology.
// Under ASan+UBSan (COL_SANITIZED) every process is several times slower: the
// runs use smaller networks and batches and get longer deadlines, and the test
// checks the same properties.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
#include "idl/proto/weights.pb.h"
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
// Transitions per gradient step; a quarter of every RL batch is expert data.
constexpr int kBatchSize = kSanitized ? 128 : 512;
constexpr int kExpertPerBatch = kBatchSize / 4;
// Pre-training updates of every run (all-expert batches).
constexpr int kPretrainSteps = 600;
// How long one run may take before the test gives up on it.
constexpr seconds kRunDeadline{kSanitized ? 420 : 240};

// What a run's episodes.csv holds: the actors of its training episodes and the
// number of evaluation episodes; bad_line is the first row with too few cells.
struct EpisodeCounts {
  std::set<int> training_actors;
  int evaluations = 0;
  std::string bad_line;
};
EpisodeCounts CountEpisodes(const std::string& path) {
  EpisodeCounts counts;
  std::istringstream lines(ReadFile(path));
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) f.push_back(cell);
    if (f.size() < 8u) {
      if (counts.bad_line.empty()) counts.bad_line = line;
      continue;
    }
    if (f[3] == "1") {
      ++counts.evaluations;
    } else {
      counts.training_actors.insert(std::stoi(f[1]));
    }
  }
  return counts;
}

class TopologyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    ++counter_;
    dir_ = (std::filesystem::temp_directory_path() /
            ("col-topology." + std::to_string(::getpid()) + "." + std::to_string(counter_)))
               .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    // 3 heuristic demonstrations are enough for a short run.
    demos_ = dir_ + "/demos.pb";
    const Status demos = integration::WriteHeuristicDemos(demos_, 3);
    ASSERT_TRUE(demos.ok()) << demos.ToString();
    // Files another run left behind are not this test's to judge.
    for (const auto& f : ShmFilesOfDomain(domain_)) shm_before_.insert(f);
    dds::ParticipantConfig pc;
    pc.domain_id = domain_;
    pc.name = "topology-test-observer";
    auto p = dds::Participant::Create(pc);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    observer_ = std::move(*p);
  }
  void TearDown() override {
    observer_.reset();
    // What a failed run left (a passing one has been checked and left nothing).
    RemoveUnusedPortsOfDomain(domain_, shm_before_);
    std::filesystem::remove_all(dir_);
  }

  // The shared-memory files of the test's domain that were not there before it.
  // REQUIRES: observer_ and the run have ended.
  std::vector<std::string> LeftInShm() const {
    std::vector<std::string> left;
    for (const auto& f : ShmFilesOfDomain(domain_)) {
      if (!shm_before_.count(f)) left.push_back(f);
    }
    return left;
  }

  // col-launch on the test's domain, its output in `log`.
  ChildProcess Launch(const std::vector<std::string>& args, const std::string& log) const {
    return ChildProcess(COL_LAUNCH_BIN, args, log, {"COL_DDS_DOMAIN=" + std::to_string(domain_)});
  }

  // 2 actors and 1 evaluator on the test's domain, progress every second, no plot.
  std::vector<std::string> TopologyFlags() const {
    return {"--actors",           "2", "--evaluators", "1", "--dds-domain", std::to_string(domain_),
            "--progress-seconds", "1", "--no-plot"};
  }

  std::vector<std::string> Args(const std::string& out, int env_steps) const {
    std::vector<std::string> args = {"--config",
                                     std::string(COL_CONFIG_DIR) + "/col-lunar-dense.toml",
                                     "--demos",
                                     demos_,
                                     "--out",
                                     out,
                                     "--pretrain-steps",
                                     std::to_string(kPretrainSteps),
                                     "--env-steps",
                                     std::to_string(env_steps),
                                     "--eval-every",
                                     "1000",
                                     "--eval-episodes",
                                     "3",
                                     "--min-replay-size",
                                     "500",
                                     "--batch-size",
                                     std::to_string(kBatchSize)};
    const std::vector<std::string> topology = TopologyFlags();
    args.insert(args.end(), topology.begin(), topology.end());
    if (kSanitized) {  // smaller networks than the config's 3 x 128
      for (const char* flag : {"--actor-hidden", "--critic-hidden"}) {
        args.insert(args.end(), {flag, "64", "64"});
      }
    }
    return args;
  }

  static int counter_;
  int domain_ = 0;
  std::string dir_, demos_;
  std::unique_ptr<dds::Participant> observer_;
  std::set<std::string> shm_before_;  // the domain's shared-memory files before the test
};
int TopologyTest::counter_ = 0;

TEST_F(TopologyTest, ShortCoLRunOverDds) {
  auto batches = dds::Reader<SampleBatch>::Create(*observer_, dds::kSampleBatches);
  auto stats = dds::Reader<Stats>::Create(*observer_, dds::kStats);
  ASSERT_TRUE(batches.ok() && stats.ok());
  const std::string out = dir_ + "/run";
  ChildProcess launch = Launch(Args(out, 4000), dir_ + "/launch.log");
  ASSERT_GT(launch.pid(), 0);

  int rl_batches = 0, pretrain_batches = 0, bad_ratio = 0;
  std::map<uint32_t, uint64_t> first_version, last_version;  // per training actor
  std::map<uint32_t, ActorStats> last_actor;                 // per training actor
  std::set<uint32_t> paced;  // training actors that reported pacing by credit
  uint64_t replay_expert = 0, replay_agent = 0, replay_inserts = 0;
  const auto until = Clock::now() + kRunDeadline;
  while (launch.running() && Clock::now() < until) {
    auto b = batches->WaitTake(milliseconds(50));
    ASSERT_TRUE(b.ok());
    for (const SampleBatch& sb : *b) {
      if (!sb.error().empty()) continue;
      int expert = 0;
      for (int k : sb.buffer()) expert += k == BUFFER_EXPERT;
      if (expert == static_cast<int>(sb.batch_size())) {
        ++pretrain_batches;  // all-expert (pre-training)
      } else {
        ++rl_batches;
        if (expert != kExpertPerBatch || sb.batch_size() != kBatchSize) ++bad_ratio;
      }
    }
    auto s = stats->Take();
    ASSERT_TRUE(s.ok());
    for (const Stats& st : *s) {
      if (st.has_actor() && !st.actor().evaluator() && st.actor().policy_version() > 0) {
        first_version.try_emplace(st.actor().actor_id(), st.actor().policy_version());
        last_version[st.actor().actor_id()] = st.actor().policy_version();
        last_actor[st.actor().actor_id()] = st.actor();
        if (st.actor().pacing() == "credit") paced.insert(st.actor().actor_id());
      }
      if (st.has_replay()) {
        replay_expert = st.replay().expert_size();
        replay_agent = st.replay().agent_size();
        replay_inserts = st.replay().inserts_total();
      }
    }
  }
  const int rc = launch.Wait(seconds(60));
  ASSERT_EQ(rc, 0) << ReadFile(dir_ + "/launch.log");

  // Both buffers filled as configured; every RL batch is exactly 1/4 expert, 3/4 agent.
  EXPECT_GT(replay_expert, 300u);  // 3 heuristic episodes are > 100 steps each
  EXPECT_GE(replay_agent, 1000u);
  // The observer may match the replay's batch writer late (discovery under load):
  // it must see most of the pre-training, not all of it.
  EXPECT_GE(pretrain_batches, kPretrainSteps / 2);
  EXPECT_GT(rl_batches, 500);
  EXPECT_EQ(bad_ratio, 0);
  // Weight versions advanced at both training actors.
  ASSERT_EQ(last_version.size(), 2u);
  for (const auto& [actor, v] : last_version) EXPECT_GT(v, first_version[actor] + 5) << actor;
  // Pacing by insert credit: the actors paused for credit instead of having their
  // chunk writes time out, and the rate limiter still held the ratio (0.5 updates
  // per env step, minus the min size and the band; the upper bound holds exactly).
  EXPECT_EQ(paced.size(), 2u);
  for (const auto& [actor, a] : last_actor) {
    SCOPED_TRACE("actor " + std::to_string(actor));
    EXPECT_GT(a.credit_pauses(), 0u);
    EXPECT_LE(a.write_retries(), 2u);
  }
  EXPECT_LE(rl_batches, static_cast<int>(replay_inserts / 2));
  EXPECT_GE(rl_batches, static_cast<int>(replay_inserts * 3 / 10));

  // Evaluation episodes were recorded and turned into metrics rows.
  const EpisodeCounts counts = CountEpisodes(out + "/episodes.csv");
  ASSERT_TRUE(counts.bad_line.empty()) << counts.bad_line;
  const std::set<int>& actors = counts.training_actors;
  const int evals = counts.evaluations;
  EXPECT_EQ(actors, (std::set<int>{0, 1}));
  EXPECT_GE(evals, 3);
  const std::string metrics = ReadFile(out + "/metrics.csv");
  EXPECT_NE(metrics.find(",train,"), std::string::npos) << metrics;
  EXPECT_TRUE(std::filesystem::exists(out + "/checkpoints/learner.ckpt"));
  EXPECT_TRUE(std::filesystem::exists(out + "/checkpoints/replay.ckpt"));
  EXPECT_NE(ReadFile(out + "/logs/col-replay.log").find(" 0 rejected chunks"), std::string::npos);

  // Nothing left behind: no process of the run, no shared-memory file of its domain.
  EXPECT_TRUE(ProcessesMentioning(out).empty());
  batches = Status(Cancelled("done"));
  stats = Status(Cancelled("done"));
  observer_.reset();
  EXPECT_EQ(LeftInShm(), std::vector<std::string>{});
}

// DAPG over DDS: two actors act with the Gaussian policy and stream to the
// replay's queue; the learner rebuilds whole episodes of the policy version it
// published last, takes an iteration on 4 of them and publishes the next
// version at once. On the wire every episode is one version's (an on-policy
// actor takes new weights only between episodes); in the learner's log every
// iteration trained on the version published just before it.
TEST_F(TopologyTest, DapgTrainsOnItsOwnEpisodesOverDds) {
  auto chunks = dds::Reader<TransitionChunk>::Create(*observer_, dds::kTransitions);
  ASSERT_TRUE(chunks.ok());
  const std::string out = dir_ + "/dapg";
  std::vector<std::string> args = {"--config",
                                   std::string(COL_CONFIG_DIR) + "/dapg-lunar-dense.toml",
                                   "--demos",
                                   demos_,
                                   "--out",
                                   out,
                                   "--env-steps",
                                   "16000",
                                   "--dapg-trajectories-per-iteration",
                                   "4",
                                   "--eval-episodes",
                                   "2"};
  const std::vector<std::string> topology = TopologyFlags();
  args.insert(args.end(), topology.begin(), topology.end());
  ChildProcess launch = Launch(args, dir_ + "/launch.log");
  ASSERT_GT(launch.pid(), 0);
  // (actor, incarnation, episode) -> the policy versions its steps were acted by.
  std::map<std::tuple<uint32_t, uint64_t, uint64_t>, std::set<uint64_t>> versions;
  const auto until = Clock::now() + kRunDeadline;
  while (launch.running() && Clock::now() < until) {
    auto taken = chunks->WaitTake(milliseconds(50));
    ASSERT_TRUE(taken.ok());
    for (const TransitionChunk& c : *taken) {
      auto& v = versions[{c.actor_id(), c.incarnation(), c.episode_id()}];
      v.insert(c.policy_version());
      for (uint64_t step_version : c.step_policy_version()) v.insert(step_version);
    }
  }
  const int rc = launch.Wait(seconds(60));
  const std::string learner_log = ReadFile(out + "/logs/col-learner.log");
  ASSERT_EQ(rc, 0) << ReadFile(dir_ + "/launch.log") << learner_log;

  EXPECT_GT(versions.size(), 12u);  // at least 3 iterations of 4 episodes
  for (const auto& [key, v] : versions) {
    EXPECT_EQ(v.size(), 1u) << "actor " << std::get<0>(key) << " episode " << std::get<2>(key)
                            << " was acted by " << v.size() << " policy versions";
  }
  // Each iteration on the version published last; the next published at once.
  std::vector<long long> trained;
  size_t from = 0, end = 0;
  for (long long v; (v = NumberAfter(learner_log, "episodes of weights version ", from, &end)) >= 0;
       from = end) {
    trained.push_back(v);
  }
  ASSERT_GE(trained.size(), 3u) << learner_log;
  EXPECT_NE(learner_log.find("DAPG iteration on 4 episodes"), std::string::npos) << learner_log;
  for (size_t k = 1; k < trained.size(); ++k) EXPECT_EQ(trained[k], trained[k - 1] + 1) << k;

  // Both actors' training episodes reached the learner; iterations were evaluated.
  const EpisodeCounts counts = CountEpisodes(out + "/episodes.csv");
  ASSERT_TRUE(counts.bad_line.empty()) << counts.bad_line;
  const std::set<int>& actors = counts.training_actors;
  const int evals = counts.evaluations;
  EXPECT_EQ(actors, (std::set<int>{0, 1}));
  EXPECT_GE(evals, 4);
  EXPECT_NE(ReadFile(out + "/metrics.csv").find(",train,"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out + "/checkpoints/learner.ckpt"));

  EXPECT_TRUE(ProcessesMentioning(out).empty());
  chunks = Status(Cancelled("done"));
  observer_.reset();
  EXPECT_EQ(LeftInShm(), std::vector<std::string>{});
}

// The actor's pid, from col-launch's "started col-actor-0 (pid N)" line.
int ActorPid(const std::string& launch_log, int nth_start) {
  size_t from = 0;
  for (int seen = 0;; ++seen) {
    size_t end = 0;
    const long long pid = NumberAfter(launch_log, "started col-actor-0 (pid ", from, &end);
    if (pid < 0) return -1;
    if (seen == nth_start) return static_cast<int>(pid);
    from = end;
  }
}

TEST_F(TopologyTest, KilledActorIsRestartedAndNoAcceptedDataIsLost) {
  auto stats = dds::Reader<Stats>::Create(*observer_, dds::kStats);
  ASSERT_TRUE(stats.ok());
  const std::string out = dir_ + "/run";
  ChildProcess launch = Launch(Args(out, 6000), dir_ + "/launch.log");
  uint64_t inserts_before_kill = 0, inserts_max = 0, agent_size_last = 0;
  bool killed = false;
  const auto until = Clock::now() + kRunDeadline;
  while (launch.running() && Clock::now() < until) {
    auto s = stats->WaitTake(milliseconds(100));
    ASSERT_TRUE(s.ok());
    for (const Stats& st : *s) {
      if (!st.has_replay()) continue;
      // Accepted data never shrinks (capacity 500k: nothing is evicted here).
      EXPECT_GE(st.replay().agent_size(), agent_size_last);
      agent_size_last = st.replay().agent_size();
      inserts_max = std::max<uint64_t>(inserts_max, st.replay().inserts_total());
    }
    if (!killed && inserts_max >= 1500) {
      const int pid = ActorPid(ReadFile(dir_ + "/launch.log"), 0);
      ASSERT_GT(pid, 0);
      ASSERT_EQ(::kill(pid, SIGKILL), 0);
      inserts_before_kill = inserts_max;
      killed = true;
    }
  }
  ASSERT_TRUE(killed);
  ASSERT_EQ(launch.Wait(seconds(60)), 0) << ReadFile(dir_ + "/launch.log");
  const std::string log = ReadFile(dir_ + "/launch.log");
  EXPECT_NE(log.find("col-actor-0"), std::string::npos);
  EXPECT_NE(log.find("restarting (1 of"), std::string::npos) << log;
  EXPECT_GT(ActorPid(log, 1), 0) << "actor 0 was not started again";
  EXPECT_GT(inserts_max, inserts_before_kill);  // the run went on
  EXPECT_GE(agent_size_last, inserts_before_kill);
  // The replay's final count covers everything it had accepted.
  const std::string replay_log = ReadFile(out + "/logs/col-replay.log");
  const long long final_inserts = NumberAfter(replay_log, "stopped: ");
  ASSERT_GE(final_inserts, 0) << replay_log;
  EXPECT_GE(static_cast<uint64_t>(final_inserts), inserts_max);
  EXPECT_TRUE(ProcessesMentioning(out).empty());

  // The killed actor's references keep the ports of the peers it wrote to: one
  // per peer, at most the 7 other participants (observer, col-launch, replay,
  // learner, actor 1, evaluator, the restarted actor 0). Removing those leaves
  // nothing of the run in /dev/shm.
  stats = Status(Cancelled("done"));
  observer_.reset();
  const std::vector<std::string> removed = RemoveUnusedPortsOfDomain(domain_, shm_before_);
  EXPECT_LE(removed.size(), 7u) << ::testing::PrintToString(removed);
  EXPECT_EQ(LeftInShm(), std::vector<std::string>{});
}

TEST_F(TopologyTest, LateJoiningSubscriberGetsCurrentWeightsAtOnce) {
  auto stats = dds::Reader<Stats>::Create(*observer_, dds::kStats);
  ASSERT_TRUE(stats.ok());
  const std::string out = dir_ + "/run";
  ChildProcess launch = Launch(Args(out, 3000), dir_ + "/launch.log");
  uint64_t learner_version = 0;
  const auto until = Clock::now() + kRunDeadline;
  while (launch.running() && Clock::now() < until && learner_version < 3) {
    auto s = stats->WaitTake(milliseconds(100));
    ASSERT_TRUE(s.ok());
    for (const Stats& st : *s) {
      if (st.has_learner()) learner_version = st.learner().weights_version();
    }
  }
  ASSERT_GE(learner_version, 3u) << "the learner never published weights";
  // A new reader, as a late actor would open it: durable weights arrive at once.
  const auto t0 = Clock::now();
  auto weights = dds::Reader<WeightSnapshot>::Create(*observer_, dds::kWeights);
  ASSERT_TRUE(weights.ok());
  auto got = weights->WaitTake(milliseconds(2000));
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  ASSERT_TRUE(got.ok());
  ASSERT_FALSE(got->empty()) << "no weights within 2 s of joining";
  EXPECT_GE(got->back().version(), learner_version);
  EXPECT_GT(got->back().tensors_size(), 0);
  RecordProperty("late_join_ms", std::to_string(ms));
  std::printf("late-joining subscriber got weights version %lu after %.1f ms\n",
              static_cast<unsigned long>(got->back().version()), ms);
  ASSERT_EQ(launch.Wait(kRunDeadline), 0) << ReadFile(dir_ + "/launch.log");
  weights = Status(Cancelled("done"));
  stats = Status(Cancelled("done"));
  observer_.reset();
  EXPECT_EQ(LeftInShm(), std::vector<std::string>{});
}

}  // namespace
}  // namespace col
