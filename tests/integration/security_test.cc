// DDS Security end to end (issue 15): deploy/security/make-credentials.sh makes
// a CA and every role's identity, col-launch runs a short secured CoL run with
// --security, and the test joins the same loopback domain three ways:
//   - a stranger without credentials subscribes to every topic and receives
//     nothing (no writer even matches), and its shutdown and forged weights
//     change nothing: the run ends by its budget;
//   - a participant with an actor's identity may publish transitions but is
//     refused a writer on col/weights and col/control by access control;
//   - an observer with the launcher's identity reads col/stats (a permitted
//     subscription) and sees the learner's weights reach the actors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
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

constexpr seconds kRunDeadline{integration::kSanitized ? 480 : 300};

class SecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ = (std::filesystem::temp_directory_path() / ("col-security." + std::to_string(::getpid())))
               .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    creds_ = dir_ + "/creds";
    const std::string make = std::string(COL_SOURCE_DIR) +
                             "/deploy/security/make-credentials.sh --actors 2 --evaluators 0 " +
                             creds_ + " > " + dir_ + "/creds.log 2>&1";
    ASSERT_EQ(std::system(make.c_str()), 0) << ReadFile(dir_ + "/creds.log");
    demos_ = dir_ + "/demos.pb";
    const Status demos = integration::WriteHeuristicDemos(demos_, 3);
    ASSERT_TRUE(demos.ok()) << demos.ToString();
    for (const auto& f : integration::ShmFilesOfDomain(domain_)) shm_before_.insert(f);
  }
  void TearDown() override {
    integration::RemoveUnusedPortsOfDomain(domain_, shm_before_);
    std::filesystem::remove_all(dir_);
  }

  std::unique_ptr<dds::Participant> Join(const std::string& name, const std::string& identity) {
    dds::ParticipantConfig pc;
    pc.domain_id = domain_;
    pc.name = name;
    if (!identity.empty()) pc.security_dir = creds_ + "/" + identity;
    auto p = dds::Participant::Create(pc);
    EXPECT_TRUE(p.ok()) << p.status().ToString();
    return p.ok() ? std::move(*p) : nullptr;
  }

  int domain_ = 0;
  std::string dir_, creds_, demos_;
  std::set<std::string> shm_before_;
};

TEST_F(SecurityTest, MissingCredentialsAreAClearError) {
  dds::ParticipantConfig pc;
  pc.domain_id = domain_;
  pc.security_dir = dir_ + "/nowhere";
  auto p = dds::Participant::Create(pc);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("identity_ca.pem is missing"), std::string::npos)
      << p.status().ToString();
}

TEST_F(SecurityTest, SecuredRunTrainsAndStrangersNeitherReadNorSteer) {
  auto stranger = Join("col-learner", "");  // the listener
  auto intruder = Join("col-launch", "");   // the writer (apart, so it does not match itself)
  auto as_actor = Join("col-actor", "actor-0");
  auto observer = Join("col-launch", "launcher");
  ASSERT_TRUE(stranger && intruder && as_actor && observer);

  // An actor's identity: its own topics yes, the learner's and the launcher's no.
  EXPECT_TRUE(dds::Writer<TransitionChunk>::Create(*as_actor, dds::kTransitions).ok());
  EXPECT_FALSE(dds::Writer<WeightSnapshot>::Create(*as_actor, dds::kWeights).ok())
      << "access control let an actor publish weights";
  EXPECT_FALSE(dds::Writer<Control>::Create(*as_actor, dds::kControl).ok())
      << "access control let an actor publish control";
  EXPECT_FALSE(dds::Reader<SampleBatch>::Create(*as_actor, dds::kSampleBatches).ok())
      << "access control let an actor read the learner's batches";

  auto s_stats = dds::Reader<Stats>::Create(*stranger, dds::kStats);
  auto s_weights = dds::Reader<WeightSnapshot>::Create(*stranger, dds::kWeights);
  auto s_transitions = dds::Reader<TransitionChunk>::Create(*stranger, dds::kTransitions);
  auto s_episodes = dds::Reader<EpisodeSummary>::Create(*stranger, dds::kEpisodes);
  auto s_batches = dds::Reader<SampleBatch>::Create(*stranger, dds::kSampleBatches);
  auto s_control = dds::Writer<Control>::Create(*intruder, dds::kControl);
  auto s_weights_out = dds::Writer<WeightSnapshot>::Create(*intruder, dds::kWeights);
  ASSERT_TRUE(s_stats.ok() && s_weights.ok() && s_transitions.ok() && s_episodes.ok() &&
              s_batches.ok() && s_control.ok() && s_weights_out.ok());
  auto o_stats = dds::Reader<Stats>::Create(*observer, dds::kStats);
  ASSERT_TRUE(o_stats.ok()) << o_stats.status().ToString();

  const std::string out = dir_ + "/run";
  std::vector<std::string> args = {"--config",
                                   std::string(COL_CONFIG_DIR) + "/col-lunar-dense.toml",
                                   "--demos",
                                   demos_,
                                   "--out",
                                   out,
                                   "--pretrain-steps",
                                   "300",
                                   "--env-steps",
                                   "5000",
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
                                   "--security",
                                   creds_,
                                   "--progress-seconds",
                                   "1",
                                   "--no-plot"};
  if (integration::kSanitized) {  // 16x less work per update (ASan: 574 s with the full size)
    for (const char* flag : {"--actor-hidden", "--critic-hidden"}) {
      args.insert(args.end(), {flag, "64", "64"});
    }
    *(std::find(args.begin(), args.end(), "--batch-size") + 1) = "128";
  }
  ChildProcess launch(COL_LAUNCH_BIN, args, dir_ + "/launch.log",
                      {"COL_DDS_DOMAIN=" + std::to_string(domain_)});

  // The observer (a permitted identity) sees the actors act with the learner's weights.
  std::map<uint32_t, uint64_t> actor_version;
  uint64_t learner_version = 0, replay_inserts = 0;
  bool attacked = false;
  const auto until = Clock::now() + kRunDeadline;
  while (launch.running() && Clock::now() < until) {
    auto s = o_stats->WaitTake(milliseconds(100));
    ASSERT_TRUE(s.ok());
    for (const Stats& st : *s) {
      if (st.has_actor()) actor_version[st.actor().actor_id()] = st.actor().policy_version();
      if (st.has_learner()) learner_version = st.learner().weights_version();
      if (st.has_replay()) replay_inserts = st.replay().inserts_total();
    }
    if (!attacked && learner_version >= 2 && !actor_version.empty() &&
        actor_version.begin()->second > 0) {
      Control k;
      k.set_command(CONTROL_SHUTDOWN);
      k.set_sender("col-launch");
      ASSERT_TRUE(s_control->Write(k).ok());
      WeightSnapshot forged;
      forged.set_version(learner_version + 1000000);
      ASSERT_TRUE(s_weights_out->Write(forged).ok());
      attacked = true;
    }
  }
  const int rc = launch.Wait(kRunDeadline);
  const std::string log = ReadFile(dir_ + "/launch.log");
  ASSERT_EQ(rc, 0) << log;
  EXPECT_TRUE(attacked) << "the run ended before the actors had weights:\n" << log;
  EXPECT_NE(log.find("learner finished its budget"), std::string::npos) << log;
  EXPECT_GE(replay_inserts, 4000u);
  EXPECT_GE(learner_version, 3u);
  for (const auto& [id, v] : actor_version) {
    EXPECT_GT(v, 0u) << "actor " << id;
    EXPECT_LT(v, 1000000u) << "actor " << id << " took the stranger's snapshot";
  }
  // The stranger saw no writer of the run and no sample of it on any topic. (Its weights
  // reader does match the intruder, unsecured like it, and gets the forged snapshot only.)
  EXPECT_EQ(s_stats->matched_writers() + s_transitions->matched_writers() +
                s_episodes->matched_writers() + s_batches->matched_writers(),
            0);
  EXPECT_LE(s_weights->matched_writers(), 1);
  EXPECT_TRUE(s_stats->Take().ok() && s_transitions->Take().ok() && s_episodes->Take().ok() &&
              s_batches->Take().ok());
  EXPECT_EQ(s_stats->taken() + s_transitions->taken() + s_episodes->taken() + s_batches->taken(),
            0u);
  auto seen = s_weights->Take();
  ASSERT_TRUE(seen.ok());
  for (const WeightSnapshot& w : *seen) {
    EXPECT_GE(w.version(), 1000000u) << "the stranger read a real weight snapshot";
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/metrics.csv") &&
               ReadFile(out + "/metrics.csv").empty());
  s_stats = Status(Cancelled("done"));
  s_weights = Status(Cancelled("done"));
  s_transitions = Status(Cancelled("done"));
  s_episodes = Status(Cancelled("done"));
  s_batches = Status(Cancelled("done"));
  s_control = Status(Cancelled("done"));
  s_weights_out = Status(Cancelled("done"));
  o_stats = Status(Cancelled("done"));
}

}  // namespace
}  // namespace col
