// Defence in depth without DDS Security (issue 15): a short col-launch run on a
// private loopback domain while the test, a second participant on the same
// domain, attacks it the three ways an unauthenticated stranger could:
//   1. a CONTROL_SHUTDOWN to every process on col/control, claiming to be
//      col-learner (before the fix: the whole run stopped within ~1.3 s);
//   2. a forged all-zero WeightSnapshot with the learner's version + 10^6
//      (before: every actor loaded it and then refused every real snapshot);
//   3. a snapshot of NaN weights with the next version.
// The run must still end by its budget with exit 0, the actors must keep taking
// the learner's real snapshots after the attack, and never act with the forged
// version; the processes log what they refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/weights.pb.h"
#include "tests/dds/domain_lease.h"
#include "tests/integration/launch_util.h"

namespace col {
namespace {

using integration::ChildProcess;
using integration::ReadFile;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr seconds kRunDeadline{integration::kSanitized ? 420 : 240};
constexpr uint64_t kForgedAhead = 1000000;

class DefenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ = (std::filesystem::temp_directory_path() / ("col-defence." + std::to_string(::getpid())))
               .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    demos_ = dir_ + "/demos.pb";
    const Status demos = integration::WriteHeuristicDemos(demos_, 3);
    ASSERT_TRUE(demos.ok()) << demos.ToString();
    for (const auto& f : integration::ShmFilesOfDomain(domain_)) shm_before_.insert(f);
    dds::ParticipantConfig pc;
    pc.domain_id = domain_;
    pc.name = "col-learner";  // the rogue claims a name the processes know
    auto p = dds::Participant::Create(pc);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    rogue_ = std::move(*p);
  }
  void TearDown() override {
    rogue_.reset();
    integration::RemoveUnusedPortsOfDomain(domain_, shm_before_);
    std::filesystem::remove_all(dir_);
  }

  int domain_ = 0;
  std::string dir_, demos_;
  std::unique_ptr<dds::Participant> rogue_;
  std::set<std::string> shm_before_;
};

TEST_F(DefenceTest, RogueShutdownForgedAndNaNWeightsAreStopped) {
  auto stats = dds::Reader<Stats>::Create(*rogue_, dds::kStats);
  ASSERT_TRUE(stats.ok());
  auto weights_in = dds::Reader<WeightSnapshot>::Create(*rogue_, dds::kWeights);
  ASSERT_TRUE(weights_in.ok());
  auto control = dds::Writer<Control>::Create(*rogue_, dds::kControl);
  ASSERT_TRUE(control.ok());

  const std::string out = dir_ + "/run";
  const int env_steps = 6000;
  std::vector<std::string> args = {"--config",
                                   std::string(COL_CONFIG_DIR) + "/col-lunar-dense.toml",
                                   "--demos",
                                   demos_,
                                   "--out",
                                   out,
                                   "--pretrain-steps",
                                   "300",
                                   "--env-steps",
                                   std::to_string(env_steps),
                                   "--eval-every",
                                   "100000",
                                   "--min-replay-size",
                                   "500",
                                   "--batch-size",
                                   "256",
                                   "--actors",
                                   "2",
                                   "--evaluators",
                                   "0",
                                   "--publish-every",
                                   "20",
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
  ChildProcess launch(COL_LAUNCH_BIN, args, dir_ + "/launch.log",
                      {"COL_DDS_DOMAIN=" + std::to_string(domain_)});

  // Wait until the actors act with the learner's weights.
  std::map<uint32_t, uint64_t> actor_version;
  WeightSnapshot real;
  const auto until = Clock::now() + kRunDeadline;
  auto all_acting = [&] {
    return actor_version.size() == 2 && actor_version.begin()->second > 0 &&
           std::next(actor_version.begin())->second > 0;
  };
  while (launch.running() && Clock::now() < until && !(all_acting() && real.version() > 0)) {
    auto s = stats->WaitTake(milliseconds(100));
    ASSERT_TRUE(s.ok());
    for (const Stats& st : *s) {
      if (st.has_actor()) actor_version[st.actor().actor_id()] = st.actor().policy_version();
    }
    auto w = weights_in->Take();
    ASSERT_TRUE(w.ok());
    if (!w->empty()) real = w->back();
  }
  ASSERT_TRUE(all_acting() && real.version() > 0) << ReadFile(dir_ + "/launch.log");
  const uint64_t attacked_at = real.version();
  // The rogue's weights writer joins once the run is up: a second writer of col/weights
  // present at the learner's start is refused as a second topology (one_topology_test).
  auto weights_out = dds::Writer<WeightSnapshot>::Create(*rogue_, dds::kWeights);
  ASSERT_TRUE(weights_out.ok());
  // Two actors and the rogue's own reader.
  (void)weights_out->WaitForReaders(3, milliseconds(10000));

  // 1. The shutdown that stopped the whole run.
  Control k;
  k.set_command(CONTROL_SHUTDOWN);
  k.set_sender("col-learner");
  k.set_sequence(1);
  ASSERT_TRUE(control->Write(k).ok());
  // 2. All zeros, version + 10^6.
  WeightSnapshot forged = real;
  for (Tensor& t : *forged.mutable_tensors()) {
    for (float& x : *t.mutable_data()) x = 0.0f;
  }
  forged.set_version(attacked_at + kForgedAhead);
  ASSERT_TRUE(weights_out->Write(forged).ok());
  // col/weights keeps the last snapshot per writer: let the actors see this one first.
  (void)weights_out->WaitForAcknowledgments(milliseconds(2000));
  std::this_thread::sleep_for(milliseconds(500));
  // 3. NaN weights with the next version.
  WeightSnapshot nan = real;
  for (Tensor& t : *nan.mutable_tensors()) {
    for (float& x : *t.mutable_data()) x = std::numeric_limits<float>::quiet_NaN();
  }
  nan.set_version(attacked_at + 1);
  ASSERT_TRUE(weights_out->Write(nan).ok());
  (void)weights_out->WaitForAcknowledgments(milliseconds(2000));
  (void)control->WaitForAcknowledgments(milliseconds(2000));

  // The actors keep taking real snapshots after the attack, and never the forged one.
  std::map<uint32_t, uint64_t> after;
  const auto attack_time = Clock::now();
  while (launch.running() && Clock::now() < until) {
    auto s = stats->WaitTake(milliseconds(100));
    ASSERT_TRUE(s.ok());
    for (const Stats& st : *s) {
      if (!st.has_actor()) continue;
      EXPECT_LT(st.actor().policy_version(), attacked_at + kForgedAhead / 2)
          << "actor " << st.actor().actor_id() << " acts with the forged snapshot";
      if (std::chrono::duration<double>(Clock::now() - attack_time).count() > 2.0) {
        after[st.actor().actor_id()] = st.actor().policy_version();
      }
    }
  }
  const int rc = launch.Wait(kRunDeadline);
  const std::string log = ReadFile(dir_ + "/launch.log");
  ASSERT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("learner finished its budget"), std::string::npos)
      << "the run did not end by its budget:\n"
      << log;
  ASSERT_EQ(after.size(), 2u) << "no actor stats after the attack:\n" << log;
  for (const auto& [id, v] : after) {
    EXPECT_GT(v, attacked_at + 1) << "actor " << id << " stopped taking the learner's weights";
  }
  // Every process ignored the shutdown and said so; the actors refused the snapshots.
  for (const char* name : {"col-replay", "col-actor-0", "col-actor-1"}) {
    EXPECT_NE(ReadFile(out + "/logs/" + name + ".log").find("ignored a shutdown"),
              std::string::npos)
        << name;
  }
  for (const char* name : {"col-actor-0", "col-actor-1"}) {
    const std::string alog = ReadFile(out + "/logs/" + name + ".log");
    EXPECT_NE(alog.find("not_matched_learner"), std::string::npos) << name << ":\n" << alog;
    EXPECT_EQ(alog.find("refused: INVALID_ARGUMENT"), std::string::npos)
        << name << ": the NaN snapshot got past the matched-learner check:\n"
        << alog;
  }
  const std::string metrics = ReadFile(out + "/metrics.csv");
  EXPECT_FALSE(metrics.empty());
  weights_in = Status(Cancelled("done"));
  weights_out = Status(Cancelled("done"));
  control = Status(Cancelled("done"));
  stats = Status(Cancelled("done"));
}

}  // namespace
}  // namespace col
