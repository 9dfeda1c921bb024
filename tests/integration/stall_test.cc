// A process stopped for 30 s (SIGSTOP, then SIGCONT) in the middle of a
// col-launch run (issue 14): the replay, the learner, one actor. 30 s is three
// DDS participant leases, so its peers give it up and find it again. Each time
// the run must go on without a deadlock: after SIGCONT the env steps and the
// updates climb well past where they were; each stall is logged once by the
// processes that wait, with what they wait for, and its end; the stopped process
// says it did not run; and at the end the replay's checkpoint holds every
// transition the actors sent, once.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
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

constexpr seconds kStop{30};
constexpr seconds kDeadline{integration::kSanitized ? 600 : 300};
// How far the run must get after SIGCONT to count as going on.
constexpr long long kStepsAfter = integration::kSanitized ? 1500 : 6000;
constexpr long long kUpdatesAfter = integration::kSanitized ? 300 : 1500;

// Env steps and updates on col-launch's newest progress line ({-1, -1} before the first).
struct Progress {
  long long env = -1, updates = -1;
};
Progress LastProgress(const std::string& launch_log) {
  const size_t at = launch_log.rfind("train    | env ");
  if (at == std::string::npos) return {};
  return {NumberAfter(launch_log, "| env ", at), NumberAfter(launch_log, "| upd ", at)};
}

// Occurs in `text`, with the text in the failure message.
#define EXPECT_LOGGED(text, needle) \
  EXPECT_NE((text).find(needle), std::string::npos) << "no '" << (needle) << "' in:\n" << (text)

class StallTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ = (fs::temp_directory_path() / ("col-stall." + std::to_string(::getpid()))).string();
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

  std::string Log(const std::string& process) const {
    return ReadFile(out() + "/logs/" + process + ".log");
  }
  std::string out() const { return dir_ + "/run"; }

  // Runs col-launch (2 actors, no evaluator, a budget it never reaches), stops
  // `target` for kStop in the RL phase, lets it go on, waits until the run is
  // well past where it was, interrupts col-launch and checks that nothing the
  // actors sent was lost or stored twice.
  void RunWithAStop(const std::string& target) {
    std::vector<std::string> args =
        integration::ShortRunArgs(COL_CONFIG_DIR, demos_, out(), domain_, 100000000, 1);
    args.insert(args.end(), {"--agent-capacity", "2000000"});
    const std::string launch_log = dir_ + "/launch.log";
    ChildProcess launch(COL_LAUNCH_BIN, args, launch_log);
    ASSERT_GT(launch.pid(), 0);
    const auto until = Clock::now() + kDeadline;
    auto wait_for = [&](auto done) {
      while (launch.running() && Clock::now() < until && !done()) {
        std::this_thread::sleep_for(milliseconds(200));
      }
      return done();
    };
    ASSERT_TRUE(wait_for([&] { return LastProgress(ReadFile(launch_log)).env >= 2000; }))
        << ReadFile(launch_log);

    const int pid = LastPid(ReadFile(launch_log), target);
    ASSERT_GT(pid, 0) << ReadFile(launch_log);
    ASSERT_EQ(::kill(pid, SIGSTOP), 0);
    const Progress at_stop = LastProgress(ReadFile(launch_log));
    std::this_thread::sleep_for(kStop);
    // Stopped, it has not been restarted or given up by col-launch.
    ASSERT_TRUE(launch.running()) << ReadFile(launch_log);
    ASSERT_EQ(::kill(pid, SIGCONT), 0);
    const Progress at_cont = LastProgress(ReadFile(launch_log));
    std::cout << target << " stopped at env " << at_stop.env << ", upd " << at_stop.updates
              << "; at SIGCONT env " << at_cont.env << ", upd " << at_cont.updates << "\n";

    // The run goes on: no deadlock.
    const bool went_on = wait_for([&] {
      const Progress p = LastProgress(ReadFile(launch_log));
      return p.env >= at_cont.env + kStepsAfter && p.updates >= at_cont.updates + kUpdatesAfter;
    });
    const Progress after = LastProgress(ReadFile(launch_log));
    EXPECT_TRUE(went_on) << "after SIGCONT of " << target << " the run reached env " << after.env
                         << ", upd " << after.updates << "\n"
                         << ReadFile(launch_log) << Log("col-replay") << Log("col-learner")
                         << Log("col-actor-0") << Log("col-actor-1");
    ASSERT_TRUE(launch.running()) << ReadFile(launch_log);
    EXPECT_EQ(ReadFile(launch_log).find("restarting ("), std::string::npos)
        << "a stopped process is not a dead one";

    ASSERT_EQ(::kill(launch.pid(), SIGINT), 0);
    int rc = -1;
    while (rc == -1 && Clock::now() < until) rc = launch.Wait(seconds(1));
    // col-launch stops its children in order on SIGINT and ends well.
    EXPECT_EQ(rc, 0) << ReadFile(launch_log);
    EXPECT_LOGGED(ReadFile(launch_log), "stopping: interrupted");

    // What the processes said about the stall, for the test's output.
    for (const char* process : {"col-replay", "col-learner", "col-actor-0", "col-actor-1"}) {
      const std::string log = Log(process);
      for (size_t at = 0, end; at < log.size(); at = end + 1) {
        end = log.find('\n', at);
        if (end == std::string::npos) end = log.size();
        const std::string line = log.substr(at, end - at);
        if (line.find("[warning]") != std::string::npos ||
            line.find("again after") != std::string::npos) {
          std::cout << line << "\n";
        }
      }
    }

    // Nothing sent was lost or stored twice.
    long long sent = 0;
    for (int a = 0; a < 2; ++a) {
      const std::string log = Log("col-actor-" + std::to_string(a));
      const long long n = NumberAfter(log, "col-actor/" + std::to_string(a) + " sent ");
      ASSERT_GT(n, 0) << log;
      sent += n;
    }
    auto ckpt = replay::ReadCheckpoint(out() + "/checkpoints/replay.ckpt");
    ASSERT_TRUE(ckpt.ok()) << ckpt.status().ToString();
    const TransitionBlock& agent = ckpt->agent();
    EXPECT_EQ(static_cast<long long>(agent.item_id_size()), sent)
        << "agent rows in the final checkpoint against transitions the actors sent";
    const int od = static_cast<int>(ckpt->env().obs_dim()),
              ad = static_cast<int>(ckpt->env().action_dim());
    std::set<std::tuple<uint32_t, uint64_t, std::string>> rows;
    for (int i = 0; i < agent.item_id_size(); ++i) {
      std::string key(reinterpret_cast<const char*>(agent.obs().data() + i * od),
                      od * sizeof(float));
      key.append(reinterpret_cast<const char*>(agent.action().data() + i * ad), ad * sizeof(float));
      rows.emplace(agent.actor_id(i), agent.episode_id(i), std::move(key));
    }
    EXPECT_EQ(static_cast<int>(rows.size()), agent.item_id_size()) << "a transition stored twice";
  }

  int domain_ = 0;
  std::string dir_, demos_;
  std::set<std::string> shm_before_;
};

TEST_F(StallTest, AStoppedReplayIsWaitedForAndTheRunGoesOn) {
  RunWithAStop("col-replay");
  if (HasFatalFailure()) return;
  EXPECT_LOGGED(Log("col-replay"), "col-replay did not run for");
  EXPECT_LOGGED(Log("col-learner"), "no batch from col-replay for");
  EXPECT_LOGGED(Log("col-learner"), "batches from col-replay again after");
  for (const char* actor : {"col-actor-0", "col-actor-1"}) {
    EXPECT_LOGGED(Log(actor), "no insert credit from col-replay for");
    EXPECT_LOGGED(Log(actor), "insert credit from col-replay again after");
  }
}

TEST_F(StallTest, AStoppedLearnerIsWaitedForAndTheRunGoesOn) {
  RunWithAStop("col-learner");
  if (HasFatalFailure()) return;
  EXPECT_LOGGED(Log("col-learner"), "col-learner did not run for");
  EXPECT_LOGGED(Log("col-replay"), "no sample request from col-learner for");
  EXPECT_LOGGED(Log("col-replay"), "sample requests from col-learner again after");
  for (const char* actor : {"col-actor-0", "col-actor-1"}) {
    EXPECT_LOGGED(Log(actor), "no new weights from col-learner for");
    EXPECT_LOGGED(Log(actor), "weights from col-learner again after");
  }
}

TEST_F(StallTest, AStoppedActorIsWaitedForAndTheRunGoesOn) {
  RunWithAStop("col-actor-1");
  if (HasFatalFailure()) return;
  EXPECT_LOGGED(Log("col-actor-1"), "col-actor/1 did not run for");
  EXPECT_LOGGED(Log("col-replay"), "no chunk from actor 1 for");
  // The stopped actor itself sends again, not only the other one.
  EXPECT_LOGGED(Log("col-replay"), "chunks from actor 1 again after");
}

}  // namespace
}  // namespace col
