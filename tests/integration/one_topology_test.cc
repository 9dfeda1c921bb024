// One topology per DDS domain and plausible values, with the real processes
// (issue 14): a second col-replay on a domain that has one is refused with a
// message naming the first one's participant, and the first keeps serving; a
// col-learner is refused when another participant already writes col/weights;
// a real col-replay serving LunarLander rejects finite but absurd transitions
// (reward 3e38, action 1e9, obs 1e9) by reason and keeps the good ones.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "envsim/environment.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
#include "idl/proto/weights.pb.h"
#include "tests/dds/domain_lease.h"
#include "tests/integration/launch_util.h"

namespace col {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

class OneTopologyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ =
        std::filesystem::temp_directory_path() / ("col_one_topology_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    dds::ParticipantConfig pc;
    pc.profile = "local-udp";
    pc.domain_id = domain_;
    pc.name = "one-topology-test";
    auto p = dds::Participant::Create(pc);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    participant_ = std::move(p).value();
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }

  std::vector<std::string> ReplayArgs(const std::string& name) const {
    return {"--log-level",
            "info",
            "serve",
            "--dds-profile",
            "local-udp",
            "--dds-domain",
            std::to_string(domain_),
            "--agent-capacity",
            "1000",
            "--min-size",
            "10",
            "--no-ratio",
            "--stats-seconds",
            "0.2",
            "--checkpoint",
            (dir_ / (name + ".ckpt")).string(),
            "--checkpoint-seconds",
            "0",
            "--exclusive-check-seconds",
            integration::kSanitized ? "6" : "3"};
  }
  std::string Bin(const char* name) const {
    return (std::filesystem::read_symlink("/proc/self/exe").parent_path() / name).string();
  }

  int domain_ = 0;
  std::filesystem::path dir_;
  std::unique_ptr<dds::Participant> participant_;
};

// A LunarLander chunk of `n` heuristic-looking steps (all values small).
TransitionChunk PlausibleChunk(uint64_t sequence, uint32_t n) {
  auto env = envsim::MakeEnvironment("lunar-lander-continuous");
  TransitionChunk c;
  c.set_actor_id(9);
  c.set_incarnation(77);
  *c.mutable_env() = (*env)->spec().ToProto();
  c.set_episode_id(sequence);
  c.set_sequence(sequence);
  c.set_num_steps(n);
  for (uint32_t k = 0; k < n; ++k) {
    for (int j = 0; j < 8; ++j) c.add_obs(0.1f * static_cast<float>(j));
    c.add_action(0.5f);
    c.add_action(-0.5f);
    c.add_reward(-1.5f);
    for (int j = 0; j < 8; ++j) c.add_next_obs(0.1f * static_cast<float>(j) + 0.01f);
    c.add_terminal(false);
    c.add_truncated(false);
  }
  return c;
}

TEST_F(OneTopologyTest, ASecondReplayIsRefusedAndAbsurdValuesAreRejectedByReason) {
  auto batches = dds::Reader<SampleBatch>::Create(*participant_, dds::kSampleBatches);
  auto stats = dds::Reader<Stats>::Create(*participant_, dds::kStats);
  auto transitions = dds::Writer<TransitionChunk>::Create(*participant_, dds::kTransitions);
  ASSERT_TRUE(batches.ok() && stats.ok() && transitions.ok());

  integration::ChildProcess first(Bin("col-replay"), ReplayArgs("first"),
                                  (dir_ / "first.log").string());
  ASSERT_TRUE(batches->WaitForWriters(1, milliseconds(60000)).ok())
      << "the first replay never came up";
  const std::vector<dds::WriterId> writers = batches->matched_writer_ids();
  ASSERT_EQ(writers.size(), 1u);
  const std::string first_guid = writers[0].participant;

  integration::ChildProcess second(Bin("col-replay"), ReplayArgs("second"),
                                   (dir_ / "second.log").string());
  const int code = second.Wait(seconds(120));
  const std::string log = integration::ReadFile((dir_ / "second.log").string());
  EXPECT_EQ(code, 1) << log;
  EXPECT_NE(log.find("another col-replay already serves DDS domain " + std::to_string(domain_)),
            std::string::npos)
      << log;
  EXPECT_NE(log.find(first_guid), std::string::npos)
      << "the refusal does not name " << first_guid << ":\n"
      << log;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "second.ckpt"))
      << "the refused replay wrote a checkpoint";

  // The first one is still the only replay and still serves: good chunks go in,
  // absurd ones are counted by reason.
  ASSERT_TRUE(transitions->WaitForReaders(1, milliseconds(30000)).ok());
  ASSERT_TRUE(transitions->Write(PlausibleChunk(0, 16)).ok());
  TransitionChunk reward = PlausibleChunk(1, 16);
  reward.set_reward(3, 3e38f);
  TransitionChunk action = PlausibleChunk(2, 16);
  action.set_action(5, 1e9f);
  TransitionChunk obs = PlausibleChunk(3, 16);
  obs.set_next_obs(17, -1e9f);
  for (const TransitionChunk* c : {&reward, &action, &obs})
    ASSERT_TRUE(transitions->Write(*c).ok());
  ASSERT_TRUE(transitions->Write(PlausibleChunk(4, 16)).ok());
  std::optional<ReplayStats> seen;
  const auto until = std::chrono::steady_clock::now() + seconds(60);
  while (!seen && std::chrono::steady_clock::now() < until) {
    auto got = stats->WaitTake(milliseconds(200));
    ASSERT_TRUE(got.ok());
    for (const Stats& s : *got) {
      if (s.source() == "col-replay" && s.has_replay() && s.replay().agent_size() == 32 &&
          s.replay().rejected_size() == 3) {
        seen = s.replay();
      }
    }
  }
  ASSERT_TRUE(seen.has_value()) << "the replay never reported 32 good rows and 3 rejections";
  EXPECT_EQ(seen->rejected().at("reward_implausible"), 1u);
  EXPECT_EQ(seen->rejected().at("action_out_of_bounds"), 1u);
  EXPECT_EQ(seen->rejected().at("obs_implausible"), 1u);
  EXPECT_EQ(seen->inserts_total(), 32u);
  EXPECT_TRUE(first.running());
  EXPECT_EQ(first.Wait(seconds(0)), -1);
}

TEST_F(OneTopologyTest, ALearnerIsRefusedWhenAnotherParticipantWritesWeights) {
  // This test's participant plays the learner already on the domain.
  auto weights = dds::Writer<WeightSnapshot>::Create(*participant_, dds::kWeights);
  ASSERT_TRUE(weights.ok());
  const std::string out = (dir_ / "run").string();
  integration::ChildProcess learner(
      Bin("col-learner"),
      {"--log-level", "info", "--env", "lunar-lander-continuous", "--out", out, "--dds-profile",
       "local-udp", "--dds-domain", std::to_string(domain_), "--exclusive-check-seconds",
       integration::kSanitized ? "6" : "3"},
      (dir_ / "learner.log").string());
  const int code = learner.Wait(seconds(120));
  const std::string log = integration::ReadFile((dir_ / "learner.log").string());
  EXPECT_EQ(code, 1) << log;
  EXPECT_NE(log.find("another col-learner already serves DDS domain"), std::string::npos) << log;
  EXPECT_NE(log.find(participant_->guid_prefix()), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(out + "/checkpoints/learner.ckpt"));
}

}  // namespace
}  // namespace col
