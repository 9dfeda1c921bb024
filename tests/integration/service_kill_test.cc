// col-replay and col-learner SIGKILLed during a run (issue 14), each restarted by
// col-launch from its own checkpoint while the run goes on to its budget.
//
// The replay, killed three times: the actors send it again every chunk its
// checkpoint lacks (RetainedChunks; the replay publishes its durable horizon with
// the insert credit), its duplicate filter drops what it had. At the end the
// replay's final checkpoint holds every transition the actors sent exactly once:
// as many agent rows as the actors' logs say they sent, none of them twice (no two
// rows of one actor's episode with the same observation and action). The agent
// buffer is bigger than the run, so nothing is evicted.
//
// The learner, killed once after a checkpoint by time: it resumes in the RL phase
// from that checkpoint, every actor takes the restarted learner's weights (whose
// versions are older than the ones it acted with), and the run ends its budget.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "replay/checkpoint.h"
#include "tests/dds/domain_lease.h"
#include "tests/integration/launch_util.h"

namespace col {
namespace {

using Clock = std::chrono::steady_clock;
using integration::ChildProcess;
using integration::LastPid;
using integration::NumberAfter;
using integration::ReadFile;
using std::chrono::milliseconds;
using std::chrono::seconds;
namespace fs = std::filesystem;

constexpr seconds kDeadline{integration::kSanitized ? 500 : 240};

// Occurrences of `needle` in `text`.
int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

class ServiceKillTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ =
        (fs::temp_directory_path() / ("col-service-kill." + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    demos_ = dir_ + "/demos.pb";
    const Status demos = integration::WriteHeuristicDemos(demos_, 3);
    ASSERT_TRUE(demos.ok()) << demos.ToString();
    for (const auto& f : integration::ShmFilesOfDomain(domain_)) shm_before_.insert(f);
  }
  void TearDown() override {
    integration::RemoveUnusedPortsOfDomain(domain_, shm_before_);
    if (!HasFailure()) fs::remove_all(dir_);
  }

  int domain_ = 0;
  std::string dir_, demos_;
  std::set<std::string> shm_before_;
};

TEST_F(ServiceKillTest, AReplayKilledThreeTimesComesBackAndLosesNoTransition) {
  const std::string out = dir_ + "/run";
  // Long enough that the RL phase outlasts the kills by more than a DDS lease (10 s):
  // a writer blocks on a dead replay's reader until the lease removes it.
  const int env_steps = integration::kSanitized ? 15000 : 50000;
  std::vector<std::string> args =
      integration::ShortRunArgs(COL_CONFIG_DIR, demos_, out, domain_, env_steps);
  args.insert(args.end(), {"--agent-capacity", "1000000", "--replay-checkpoint-seconds", "1.5"});
  const std::string launch_log = dir_ + "/launch.log";
  ChildProcess launch(COL_LAUNCH_BIN, args, launch_log);
  ASSERT_GT(launch.pid(), 0);

  const std::string replay_log = out + "/logs/col-replay.log";
  const std::string learner_log = out + "/logs/col-learner.log";
  const auto until = Clock::now() + kDeadline;
  auto wait_for = [&](auto done) {
    while (launch.running() && Clock::now() < until && !done()) {
      std::this_thread::sleep_for(milliseconds(100));
    }
    return done();
  };
  ASSERT_TRUE(wait_for([&] {
    return ReadFile(learner_log).find("RL phase: weights version") != std::string::npos;
  })) << ReadFile(launch_log);

  // Three kills at random moments of the RL phase, each once the previous replay is serving,
  // the first once a replay checkpoint exists: three pauses shorter than the checkpoint period
  // (about one run in 15) left none, and no restart could restore one.
  ASSERT_TRUE(wait_for([&] {
    return ReadFile(replay_log).find("replay.ckpt written") != std::string::npos;
  })) << ReadFile(replay_log);
  std::mt19937 rng(static_cast<unsigned>(::getpid()));
  std::uniform_int_distribution<int> pause_ms(500, 3000);
  for (int kill = 1; kill <= 3; ++kill) {
    std::this_thread::sleep_for(milliseconds(pause_ms(rng)));
    ASSERT_TRUE(launch.running()) << ReadFile(launch_log);
    const int pid = LastPid(ReadFile(launch_log), "col-replay");
    ASSERT_GT(pid, 0) << ReadFile(launch_log);
    ASSERT_EQ(::kill(pid, SIGKILL), 0) << "replay pid " << pid;
    ASSERT_TRUE(wait_for([&] {
      return Count(ReadFile(replay_log), "col-replay serving env") == kill + 1;
    })) << "replay not back after kill "
        << kill << "\n"
        << ReadFile(launch_log) << ReadFile(replay_log);
  }

  // The run ends by its budget.
  int rc = -1;
  while (rc == -1 && Clock::now() < until) rc = launch.Wait(seconds(1));
  ASSERT_EQ(rc, 0) << ReadFile(launch_log);
  const std::string replay = ReadFile(replay_log);
  // Each restart restored the newest checkpoint (or, killed before the first one was
  // written, started from the demonstrations again).
  EXPECT_EQ(Count(replay, "restored " + out + "/checkpoints/replay.ckpt") +
                Count(replay, "replay.ckpt does not exist, starting empty"),
            3)
      << replay;
  EXPECT_GE(Count(replay, "restored " + out + "/checkpoints/replay.ckpt"), 1) << replay;
  EXPECT_NE(ReadFile(launch_log).find("col-replay (pid"), std::string::npos);
  EXPECT_EQ(Count(ReadFile(launch_log), "restarting ("), 3) << ReadFile(launch_log);

  // What the actors sent, by their own count, and what they sent again.
  long long sent = 0;
  int resent_to_restarted = 0;
  for (int a = 0; a < 2; ++a) {
    const std::string name = "col-actor-" + std::to_string(a);
    const std::string log = ReadFile(out + "/logs/" + name + ".log");
    const long long n = NumberAfter(log, "col-actor/" + std::to_string(a) + " sent ");
    ASSERT_GT(n, 0) << log;
    sent += n;
    resent_to_restarted += Count(log, "col-replay was restarted");
    EXPECT_EQ(log.find("dropped from the"), std::string::npos) << log;
  }
  // In Release every run so far had chunks to send again (4-6 resends); under ASan the actors
  // are slow enough that everything they sent may be durable at each kill (seen once: 0), and
  // there the test checks the same path for memory errors and the exact count only.
  if (!integration::kSanitized) {
    EXPECT_GE(resent_to_restarted, 1)
        << "no actor had anything to send again: the test proves nothing";
  }

  // Everything is in the final checkpoint, once.
  auto ckpt = replay::ReadCheckpoint(out + "/checkpoints/replay.ckpt");
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().ToString();
  const TransitionBlock& agent = ckpt->agent();
  EXPECT_EQ(static_cast<long long>(agent.item_id_size()), sent)
      << "agent rows in the final checkpoint against transitions the actors sent";
  EXPECT_EQ(static_cast<long long>(ckpt->inserts_total()), sent);
  const int od = static_cast<int>(ckpt->env().obs_dim()),
            ad = static_cast<int>(ckpt->env().action_dim());
  std::set<std::tuple<uint32_t, uint64_t, std::string>> rows;
  for (int i = 0; i < agent.item_id_size(); ++i) {
    std::string key(reinterpret_cast<const char*>(agent.obs().data() + i * od), od * sizeof(float));
    key.append(reinterpret_cast<const char*>(agent.action().data() + i * ad), ad * sizeof(float));
    rows.emplace(agent.actor_id(i), agent.episode_id(i), std::move(key));
  }
  EXPECT_EQ(static_cast<int>(rows.size()), agent.item_id_size()) << "a transition stored twice";
  // The duplicates the actors sent again were recognised as such (or there were none).
  const auto dup = ckpt->rejected().find("duplicate");
  std::cout << "actors sent " << sent << " transitions; agent rows " << agent.item_id_size()
            << "; duplicates refused " << (dup == ckpt->rejected().end() ? 0 : dup->second)
            << "; resends to a restarted replay " << resent_to_restarted << "\n";
}

TEST_F(ServiceKillTest, AKilledLearnerResumesFromItsCheckpointAndTheActorsTakeItsWeights) {
  const std::string out = dir_ + "/run";
  const int env_steps = integration::kSanitized ? 12000 : 60000;
  std::vector<std::string> args =
      integration::ShortRunArgs(COL_CONFIG_DIR, demos_, out, domain_, env_steps);
  args.insert(args.end(), {"--learner-checkpoint-seconds", "1"});
  const std::string launch_log = dir_ + "/launch.log";
  ChildProcess launch(COL_LAUNCH_BIN, args, launch_log);
  ASSERT_GT(launch.pid(), 0);
  const std::string learner_log = out + "/logs/col-learner.log";
  const std::string learner_ckpt = out + "/checkpoints/learner.ckpt";
  const auto until = Clock::now() + kDeadline;
  auto wait_for = [&](auto done) {
    while (launch.running() && Clock::now() < until && !done()) {
      std::this_thread::sleep_for(milliseconds(100));
    }
    return done();
  };
  ASSERT_TRUE(wait_for([&] {
    return ReadFile(learner_log).find("RL phase: weights version") != std::string::npos;
  })) << ReadFile(launch_log);
  // A checkpoint by time in the RL phase, then a kill at a random moment after it.
  const auto rl_started = fs::file_time_type::clock::now();
  ASSERT_TRUE(wait_for([&] {
    std::error_code ec;
    return fs::last_write_time(learner_ckpt, ec) > rl_started + seconds(1);
  })) << "no checkpoint by time: "
      << ReadFile(learner_log);
  std::mt19937 rng(static_cast<unsigned>(::getpid()));
  std::this_thread::sleep_for(milliseconds(std::uniform_int_distribution<int>(200, 1500)(rng)));
  const int pid = LastPid(ReadFile(launch_log), "col-learner");
  ASSERT_GT(pid, 0) << ReadFile(launch_log);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);

  int rc = -1;
  while (rc == -1 && Clock::now() < until) rc = launch.Wait(seconds(1));
  ASSERT_EQ(rc, 0) << ReadFile(launch_log);
  const std::string launch_text = ReadFile(launch_log);
  EXPECT_NE(launch_text.find("learner finished its budget"), std::string::npos) << launch_text;
  EXPECT_EQ(Count(launch_text, "restarting ("), 1) << launch_text;
  const std::string learner = ReadFile(learner_log);
  ASSERT_EQ(Count(learner, "resumed from " + learner_ckpt), 1) << learner;
  const size_t resumed = learner.find("resumed from ");
  const long long update = NumberAfter(learner, ": update ", resumed);
  EXPECT_GT(update, 100) << "resumed from the end of pre-training, not from a checkpoint by time";
  // Every actor took the restarted learner's weights, older versions though they are.
  for (int a = 0; a < 2; ++a) {
    const std::string log = ReadFile(out + "/logs/col-actor-" + std::to_string(a) + ".log");
    EXPECT_NE(log.find("a new col-learner (participant"), std::string::npos) << log;
  }
}

}  // namespace
}  // namespace col
