// col-launch killed with SIGKILL (issue 14): its children, told by
// PR_SET_PDEATHSIG (once per dying thread of col-launch), end in order and write
// their final checkpoints (the replay's and the learner's files are rewritten
// after the kill); no process of the run is left; the shared-memory ports
// col-launch itself leaves are removed by `col-launch --clean --dds-domain D`,
// which touches nothing of a live participant.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "idl/dds/participant.h"
#include "tests/dds/domain_lease.h"
#include "tests/integration/launch_util.h"

namespace col {
namespace {

using Clock = std::chrono::steady_clock;
using integration::ChildProcess;
using integration::ReadFile;
using std::chrono::milliseconds;
using std::chrono::seconds;
namespace fs = std::filesystem;

constexpr seconds kDeadline{integration::kSanitized ? 300 : 150};

class LaunchKillTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ = (fs::temp_directory_path() / ("col-launch-kill." + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    demos_ = dir_ + "/demos.pb";
    const Status demos = integration::WriteHeuristicDemos(demos_, 3);
    ASSERT_TRUE(demos.ok()) << demos.ToString();
    for (const auto& f : integration::ShmFilesOfDomain(domain_)) shm_before_.insert(f);
  }
  void TearDown() override {
    integration::RemoveUnusedPortsOfDomain(domain_, shm_before_);
    fs::remove_all(dir_);
  }
  std::set<std::string> NewShmFiles() const {
    std::set<std::string> out;
    for (const auto& f : integration::ShmFilesOfDomain(domain_)) {
      if (!shm_before_.count(f)) out.insert(f);
    }
    return out;
  }

  int domain_ = 0;
  std::string dir_, demos_;
  std::set<std::string> shm_before_;
};

TEST_F(LaunchKillTest, ChildrenCheckpointAndCleanRemovesWhatTheLauncherLeft) {
  const std::string out = dir_ + "/run";
  std::vector<std::string> args = {"--config",
                                   std::string(COL_CONFIG_DIR) + "/col-lunar-dense.toml",
                                   "--demos",
                                   demos_,
                                   "--out",
                                   out,
                                   "--pretrain-steps",
                                   "200",
                                   "--env-steps",
                                   "1000000",
                                   "--eval-every",
                                   "100000",
                                   "--min-replay-size",
                                   "500",
                                   "--batch-size",
                                   "128",
                                   "--actors",
                                   "2",
                                   "--evaluators",
                                   "0",
                                   "--replay-checkpoint-seconds",
                                   "3600",
                                   "--dds-domain",
                                   std::to_string(domain_),
                                   "--progress-seconds",
                                   "1",
                                   "--no-plot"};
  if (integration::kSanitized) {
    for (const char* flag : {"--actor-hidden", "--critic-hidden"}) {
      args.insert(args.end(), {flag, "64", "64"});
    }
  }
  ChildProcess launch(COL_LAUNCH_BIN, args, dir_ + "/launch.log");
  ASSERT_GT(launch.pid(), 0);

  // Into the RL phase, with actors stepping for a moment.
  const std::string learner_log = out + "/logs/col-learner.log";
  const auto until = Clock::now() + kDeadline;
  while (launch.running() && Clock::now() < until &&
         ReadFile(learner_log).find("RL phase: weights version") == std::string::npos) {
    std::this_thread::sleep_for(milliseconds(200));
  }
  ASSERT_TRUE(launch.running()) << ReadFile(dir_ + "/launch.log");
  ASSERT_NE(ReadFile(learner_log).find("RL phase"), std::string::npos)
      << ReadFile(dir_ + "/launch.log");
  std::this_thread::sleep_for(seconds(2));

  const std::string replay_ckpt = out + "/checkpoints/replay.ckpt";
  const std::string learner_ckpt = out + "/checkpoints/learner.ckpt";
  const auto killed_at = fs::file_time_type::clock::now();
  ASSERT_EQ(::kill(launch.pid(), SIGKILL), 0);
  EXPECT_NE(launch.Wait(seconds(10)), -1) << "col-launch outlived SIGKILL";

  // Every child ends by itself (its parent is gone), checkpointing on the way.
  auto left = integration::ProcessesMentioning(out);
  const auto children_until = Clock::now() + seconds(integration::kSanitized ? 120 : 60);
  while (!left.empty() && Clock::now() < children_until) {
    std::this_thread::sleep_for(milliseconds(200));
    left = integration::ProcessesMentioning(out);
  }
  ASSERT_TRUE(left.empty()) << left.size() << " process(es) of the run still up, first pid "
                            << left.front();
  ASSERT_TRUE(fs::exists(replay_ckpt));
  ASSERT_TRUE(fs::exists(learner_ckpt));
  EXPECT_GE(fs::last_write_time(replay_ckpt), killed_at) << "no final replay checkpoint";
  EXPECT_GE(fs::last_write_time(learner_ckpt), killed_at) << "no final learner checkpoint";
  const std::string replay_log = ReadFile(out + "/logs/col-replay.log");
  EXPECT_NE(replay_log.find("checkpoint " + replay_ckpt + " written"), std::string::npos)
      << replay_log;

  // The launcher's own ports stay behind (it had no chance to close them) ...
  const std::set<std::string> stale = NewShmFiles();
  ASSERT_FALSE(stale.empty()) << "col-launch left no shared-memory file: nothing to clean";
  // ... until --clean removes them.
  auto run_clean = [&](const std::string& log) {
    ChildProcess clean(COL_LAUNCH_BIN, {"--clean", "--dds-domain", std::to_string(domain_)}, log);
    const int rc = clean.Wait(seconds(30));
    EXPECT_EQ(rc, 0) << ReadFile(log);
    EXPECT_NE(ReadFile(log).find("col-launch --clean: removed"), std::string::npos)
        << ReadFile(log);
  };
  run_clean(dir_ + "/clean1.log");
  EXPECT_TRUE(NewShmFiles().empty())
      << NewShmFiles().size() << " file(s) left, e.g. " << *NewShmFiles().begin();
  EXPECT_NE(ReadFile(dir_ + "/clean1.log").find("/dev/shm/fastrtps_port"), std::string::npos)
      << ReadFile(dir_ + "/clean1.log");

  // A live participant's ports on the domain are never touched.
  dds::ParticipantConfig pc;
  pc.domain_id = domain_;
  auto live = dds::Participant::Create(pc);
  ASSERT_TRUE(live.ok()) << live.status().ToString();
  const std::set<std::string> live_files = NewShmFiles();
  ASSERT_FALSE(live_files.empty());
  run_clean(dir_ + "/clean2.log");
  EXPECT_EQ(NewShmFiles(), live_files);
  live->reset();
}

}  // namespace
}  // namespace col
