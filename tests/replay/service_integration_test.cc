// col-replay serve as a real process on a private DDS domain (UDP on loopback,
// no shared-memory files): transitions and a demonstration in, a sample request
// answered with the request id echoed, a bad chunk counted, a retransmitted chunk
// rejected as duplicate while a restarted actor's chunk is accepted, a checkpoint
// written on SIGTERM, and a restart that restores it (and still knows the retransmit).
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "idl/base/subprocess.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/stats.pb.h"
#include "replay/checkpoint.h"
#include "tests/dds/domain_lease.h"
#include "tests/replay/test_util.h"

extern char** environ;

namespace col::replay {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr uint64_t kIncarnation = 0x1111, kRestartedIncarnation = 0x2222;

// Chunk i of actor 5: episode 16 i, steps 0..15.
TransitionChunk ActorChunk(uint64_t i, uint64_t incarnation) {
  TransitionChunk c = testing::IndexedChunk(16, 16 * i, 5, i);
  c.set_incarnation(incarnation);
  return c;
}

// A child process, killed (by its pid) if the test ends before it exits.
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], nullptr, nullptr, args.data(), environ) != 0) pid_ = -1;
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  // Sends SIGTERM and waits (bounded) for the exit; returns the exit status
  // (128 + signal when killed by one) or -1 when still running.
  int Terminate(seconds budget) {
    ::kill(pid_, SIGTERM);
    const std::optional<int> code = WaitForExit(pid_, budget);
    if (code) pid_ = -1;
    return code.value_or(-1);
  }

 private:
  pid_t pid_ = -1;
};

// col-replay sits next to this test binary (build/<preset>/bin/).
std::string Binary() {
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe");
  return (self.parent_path() / "col-replay").string();
}

// Reads stats until `ok(stats)` holds or the budget runs out.
template <typename Pred>
std::optional<ReplayStats> AwaitStats(dds::Reader<Stats>& reader, Pred ok, seconds budget) {
  const auto until = std::chrono::steady_clock::now() + budget;
  while (std::chrono::steady_clock::now() < until) {
    auto got = reader.WaitTake(milliseconds(200));
    if (!got.ok()) return std::nullopt;
    for (const Stats& s : *got) {
      if (s.source() == "col-replay" && s.has_replay() && ok(s.replay())) return s.replay();
    }
  }
  return std::nullopt;
}

class ReplayServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ = std::filesystem::temp_directory_path() /
           ("col_replay_service_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    checkpoint_ = (dir_ / "replay.ckpt").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::vector<std::string> Args(bool restore) const {
    std::vector<std::string> a = {Binary(),
                                  "--log-level",
                                  "warn",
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
                                  "0.1",
                                  "--checkpoint",
                                  checkpoint_,
                                  "--checkpoint-seconds",
                                  "0"};
    if (restore) a.push_back("--restore");
    return a;
  }

  int domain_ = 0;
  std::filesystem::path dir_;
  std::string checkpoint_;
};

TEST_F(ReplayServiceTest, ServesBatchesCountsRejectsAndCheckpointsOnSigterm) {
  ASSERT_TRUE(std::filesystem::exists(Binary())) << Binary();
  dds::ParticipantConfig pc;
  pc.profile = "local-udp";
  pc.domain_id = domain_;
  pc.name = "replay-service-test";
  auto participant = dds::Participant::Create(pc);
  ASSERT_TRUE(participant.ok()) << participant.status().ToString();
  {
    auto transitions = dds::Writer<TransitionChunk>::Create(**participant, dds::kTransitions);
    auto demos = dds::Writer<Demonstration>::Create(**participant, dds::kDemonstrations);
    auto requests = dds::Writer<SampleRequest>::Create(**participant, dds::kSampleRequests);
    auto batches = dds::Reader<SampleBatch>::Create(**participant, dds::kSampleBatches);
    auto stats = dds::Reader<Stats>::Create(**participant, dds::kStats);
    ASSERT_TRUE(transitions.ok() && demos.ok() && requests.ok() && batches.ok() && stats.ok());

    Child replay(Args(false));
    ASSERT_TRUE(replay.started());
    ASSERT_TRUE(transitions->WaitForReaders(1, milliseconds(30000)).ok());
    ASSERT_TRUE(demos->WaitForReaders(1, milliseconds(30000)).ok());
    ASSERT_TRUE(requests->WaitForReaders(1, milliseconds(30000)).ok());
    ASSERT_TRUE(batches->WaitForWriters(1, milliseconds(30000)).ok());

    Demonstration demo;
    *demo.mutable_env() = LanderSpec();
    demo.set_source("test");
    *demo.mutable_episode() = testing::IndexedEpisode(10, 0);
    ASSERT_TRUE(demos->Write(demo).ok());
    for (uint64_t i = 0; i < 4; ++i)
      ASSERT_TRUE(transitions->Write(ActorChunk(i, kIncarnation)).ok());
    TransitionChunk bad = testing::IndexedChunk(4, 0, 5, 4);
    bad.mutable_env()->set_obs_dim(6);
    ASSERT_TRUE(transitions->Write(bad).ok());
    // A retransmit of chunk 2, then actor 5 restarted after a crash: a new
    // incarnation whose episode ids and steps start at 0 again.
    ASSERT_TRUE(transitions->Write(ActorChunk(2, kIncarnation)).ok());
    ASSERT_TRUE(transitions->Write(ActorChunk(0, kRestartedIncarnation)).ok());
    auto filled = AwaitStats(
        *stats,
        [](const ReplayStats& s) {
          return s.agent_size() == 80 && s.expert_size() == 10 &&
                 s.rejected().contains("obs_dim") && s.rejected().contains("duplicate");
        },
        seconds(30));
    ASSERT_TRUE(filled.has_value()) << "the replay never reported 10 expert + 80 agent rows";
    // Conserved: 7 chunks sent = 5 accepted (80 transitions) + 2 rejected.
    EXPECT_EQ(filled->rejected().at("obs_dim"), 1u);
    EXPECT_EQ(filled->rejected().at("duplicate"), 1u);
    EXPECT_EQ(filled->rejected().size(), 2u);
    EXPECT_EQ(filled->inserts_total(), 80u);

    SampleRequest request;
    request.set_learner_id(1);
    request.set_request_id(42);
    request.set_batch_size(32);
    request.set_timeout_ms(5000);
    ASSERT_TRUE(requests->Write(request).ok());
    std::optional<SampleBatch> reply;
    for (int i = 0; i < 150 && !reply; ++i) {
      auto got = batches->WaitTake(milliseconds(200));
      ASSERT_TRUE(got.ok());
      for (const SampleBatch& b : *got) {
        if (b.request_id() == 42) reply = b;
      }
    }
    ASSERT_TRUE(reply.has_value()) << "no answer to request 42";
    EXPECT_EQ(reply->learner_id(), 1u);
    EXPECT_TRUE(reply->error().empty()) << reply->error();
    auto batch = BatchFromProto(*reply);
    ASSERT_TRUE(batch.ok()) << batch.status().ToString();
    EXPECT_EQ(batch->size, 32);
    EXPECT_EQ(batch->CountExpert(), 8);
    testing::ExpectRowsConsistent(*batch);

    EXPECT_EQ(replay.Terminate(seconds(30)), 0);
  }
  ASSERT_TRUE(std::filesystem::exists(checkpoint_));
  auto local = testing::MakeTable(testing::OpenConfig("fixed_ratio", 1000));
  ASSERT_TRUE(RestoreCheckpoint(checkpoint_, local.get()).ok());
  EXPECT_EQ(local->Sizes().expert, 10);
  EXPECT_EQ(local->Sizes().agent, 80);

  // A restart with --restore serves the same contents, and a chunk accepted before
  // the restart is still a duplicate after it.
  {
    auto stats = dds::Reader<Stats>::Create(**participant, dds::kStats);
    auto transitions = dds::Writer<TransitionChunk>::Create(**participant, dds::kTransitions);
    ASSERT_TRUE(stats.ok() && transitions.ok());
    Child replay(Args(true));
    ASSERT_TRUE(replay.started());
    auto restored = AwaitStats(
        *stats, [](const ReplayStats& s) { return s.agent_size() == 80; }, seconds(30));
    ASSERT_TRUE(restored.has_value()) << "the restarted replay did not restore its checkpoint";
    EXPECT_EQ(restored->expert_size(), 10u);
    EXPECT_EQ(restored->inserts_total(), 80u);
    ASSERT_TRUE(transitions->WaitForReaders(1, milliseconds(30000)).ok());
    ASSERT_TRUE(transitions->Write(ActorChunk(3, kIncarnation)).ok());
    ASSERT_TRUE(transitions->Write(ActorChunk(4, kIncarnation)).ok());
    auto after = AwaitStats(
        *stats, [](const ReplayStats& s) { return s.agent_size() == 96; }, seconds(30));
    ASSERT_TRUE(after.has_value()) << "the restarted replay did not take chunk 4";
    EXPECT_EQ(after->rejected().at("duplicate"), 2u);
    EXPECT_EQ(after->inserts_total(), 96u);
    EXPECT_EQ(replay.Terminate(seconds(30)), 0);
  }
}

}  // namespace
}  // namespace col::replay
