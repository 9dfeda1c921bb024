#include "replay/checkpoint.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "idl/checkpoint_file.h"
#include "tests/replay/test_util.h"

namespace col::replay {
namespace {

using std::chrono::milliseconds;
using testing::IndexedChunk;

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("col_replay_ckpt_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // A table that has wrapped its ring, seen priority updates and rejections.
  static std::unique_ptr<ReplayTable> Filled(const std::string& selector) {
    auto table = testing::MakeTable(testing::OpenConfig(selector, 100));
    EXPECT_TRUE(
        table->InsertDemoEpisodes({testing::IndexedEpisode(20, 0), testing::IndexedEpisode(15, 20)})
            .ok());
    for (uint64_t i = 0; i < 9; ++i)
      EXPECT_TRUE(table->InsertChunk(IndexedChunk(16, 16 * i, 3, i)).ok());
    TransitionChunk bad = IndexedChunk(4, 0);
    bad.mutable_env()->set_obs_dim(3);
    EXPECT_FALSE(table->InsertChunk(bad).ok());
    for (int b = 0; b < 5; ++b) {
      auto batch = table->Sample(32, false, milliseconds(0));
      EXPECT_TRUE(batch.ok());
      std::vector<float> p;
      for (size_t i = 0; i < batch->item_id.size(); ++i) p.push_back(0.1f * static_cast<float>(i));
      EXPECT_TRUE(table->UpdatePriorities(batch->item_id, p).ok());
    }
    return table;
  }

  std::filesystem::path dir_;
};

void ExpectSameBatches(ReplayTable* a, ReplayTable* b, bool expert_only) {
  for (int i = 0; i < 10; ++i) {
    auto x = a->Sample(64, expert_only, milliseconds(0));
    auto y = b->Sample(64, expert_only, milliseconds(0));
    ASSERT_TRUE(x.ok() && y.ok());
    ASSERT_EQ(x->item_id, y->item_id);
    ASSERT_EQ(x->obs, y->obs);
    ASSERT_EQ(x->reward, y->reward);
    ASSERT_EQ(x->probability, y->probability);
    ASSERT_EQ(x->weight, y->weight);
  }
}

TEST_F(CheckpointTest, RoundTripRestoresContentsAndSampling) {
  for (const char* selector : {"fixed_ratio", "uniform", "prioritized"}) {
    SCOPED_TRACE(selector);
    auto table = Filled(selector);
    const std::string path = Path(std::string(selector) + ".ckpt");
    ASSERT_TRUE(SaveCheckpoint(*table, path).ok());
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    auto restored = testing::MakeTable(testing::OpenConfig(selector, 100));
    const Status st = RestoreCheckpoint(path, restored.get());
    ASSERT_TRUE(st.ok()) << st.ToString();
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(table->ToCheckpoint(),
                                                                   restored->ToCheckpoint()));
    const ReplayStats a = table->Stats(), b = restored->Stats();
    EXPECT_EQ(b.expert_size(), 35u);
    EXPECT_EQ(b.agent_size(), 100u);
    EXPECT_EQ(b.evicted_total(), a.evicted_total());
    EXPECT_EQ(b.rejected().at("obs_dim"), 1u);
    EXPECT_EQ(b.inserts_total(), a.inserts_total());
    // The RNG state travels with the checkpoint; reseeding both agrees too.
    ExpectSameBatches(table.get(), restored.get(), false);
    table->Seed(42);
    restored->Seed(42);
    ExpectSameBatches(table.get(), restored.get(), true);
    // New inserts get the same ids on both.
    ASSERT_TRUE(table->InsertChunk(IndexedChunk(8, 500, 3, 9)).ok());
    ASSERT_TRUE(restored->InsertChunk(IndexedChunk(8, 500, 3, 9)).ok());
    ExpectSameBatches(table.get(), restored.get(), false);
  }
}

TEST_F(CheckpointTest, SmallerCapacityKeepsTheNewestItems) {
  auto table = Filled("prioritized");
  const std::string path = Path("shrink.ckpt");
  ASSERT_TRUE(SaveCheckpoint(*table, path).ok());
  auto restored = testing::MakeTable(testing::OpenConfig("prioritized", 40));
  ASSERT_TRUE(RestoreCheckpoint(path, restored.get()).ok());
  EXPECT_EQ(restored->Sizes().agent, 40);
  const ReplayCheckpoint c = restored->ToCheckpoint();
  ASSERT_EQ(c.agent().size(), 40u);
  const ReplayCheckpoint original = table->ToCheckpoint();
  EXPECT_EQ(c.agent().item_id(0), original.agent().item_id(60));
  EXPECT_EQ(c.priorities().item_id_size(), 75);
}

TEST_F(CheckpointTest, QueueResumesWithItsUnsampledItemsInOrder) {
  // Capacity 50 and 64 inserted: the ring wrapped and 14 unsampled items were dropped.
  auto table = testing::MakeTable(testing::OpenConfig("queue", 50));
  for (uint64_t i = 0; i < 4; ++i)
    ASSERT_TRUE(table->InsertChunk(IndexedChunk(16, 16 * i, 1, i)).ok());
  std::vector<float> before;
  for (int b = 0; b < 3; ++b) {  // hands out rows 14..37, leaves 38..63 pending
    auto batch = table->Sample(8, false, milliseconds(0));
    ASSERT_TRUE(batch.ok()) << batch.status().ToString();
    before.insert(before.end(), batch->reward.begin(), batch->reward.end());
  }
  EXPECT_FLOAT_EQ(before.front(), 14.0f);
  const std::string path = Path("queue.ckpt");
  ASSERT_TRUE(SaveCheckpoint(*table, path).ok());
  EXPECT_EQ(table->ToCheckpoint().priorities().queue_pending_item_id_size(), 26);

  auto restored = testing::MakeTable(testing::OpenConfig("queue", 50));
  ASSERT_TRUE(RestoreCheckpoint(path, restored.get()).ok());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(table->ToCheckpoint(),
                                                                 restored->ToCheckpoint()));
  // The restored queue serves exactly the items the original had not handed out, in order,
  // then new ones after them.
  ASSERT_TRUE(restored->InsertChunk(IndexedChunk(6, 64, 1, 4)).ok());
  std::vector<float> after;
  for (int b = 0; b < 4; ++b) {
    auto batch = restored->Sample(8, false, milliseconds(0));
    ASSERT_TRUE(batch.ok()) << batch.status().ToString();
    after.insert(after.end(), batch->reward.begin(), batch->reward.end());
  }
  ASSERT_EQ(after.size(), 32u);
  for (size_t i = 0; i < after.size(); ++i)
    EXPECT_FLOAT_EQ(after[i], 38.0f + static_cast<float>(i));
  EXPECT_EQ(restored->Sample(1, false, milliseconds(0)).status().code(),
            StatusCode::kDeadlineExceeded);

  // A smaller capacity keeps only the newest rows; the pending ones among them stay pending.
  auto shrunk = testing::MakeTable(testing::OpenConfig("queue", 10));
  ASSERT_TRUE(RestoreCheckpoint(path, shrunk.get()).ok());
  auto batch = shrunk->Sample(10, false, milliseconds(0));
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  EXPECT_FLOAT_EQ(batch->reward.front(), 54.0f);
  EXPECT_FLOAT_EQ(batch->reward.back(), 63.0f);
}

TEST_F(CheckpointTest, CorruptTruncatedAndMismatchedFilesAreRefused) {
  auto table = Filled("prioritized");
  const std::string path = Path("good.ckpt");
  ASSERT_TRUE(SaveCheckpoint(*table, path).ok());
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& data) {
    std::ofstream(Path(name), std::ios::binary) << data;
    return Path(name);
  };
  auto target = testing::MakeTable(testing::OpenConfig("prioritized", 100));
  ASSERT_TRUE(target->InsertChunk(IndexedChunk(3, 0)).ok());
  const auto before = target->ToCheckpoint();

  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x5a;
  Status st = RestoreCheckpoint(write("flipped.ckpt", flipped), target.get());
  EXPECT_EQ(st.code(), StatusCode::kDataLoss) << st.ToString();

  st = RestoreCheckpoint(write("truncated.ckpt", bytes.substr(0, bytes.size() / 3)), target.get());
  EXPECT_EQ(st.code(), StatusCode::kDataLoss) << st.ToString();

  st = RestoreCheckpoint(write("empty.ckpt", ""), target.get());
  EXPECT_EQ(st.code(), StatusCode::kDataLoss) << st.ToString();

  CheckpointEnvelope other;
  other.set_format("col.learner.v1");
  other.set_payload("x");
  other.set_checksum(col::Fnv1a64("x"));
  st = RestoreCheckpoint(write("learner.ckpt", other.SerializeAsString()), target.get());
  EXPECT_EQ(st.code(), StatusCode::kDataLoss);
  EXPECT_NE(st.message().find("col.learner.v1"), std::string::npos);

  st = RestoreCheckpoint(Path("missing.ckpt"), target.get());
  EXPECT_EQ(st.code(), StatusCode::kNotFound);

  EnvSpec small = LanderSpec();
  small.set_obs_dim(6);
  auto mismatched = ReplayTable::Create(small, testing::OpenConfig("prioritized", 100));
  ASSERT_TRUE(mismatched.ok());
  st = RestoreCheckpoint(path, mismatched->get());
  EXPECT_EQ(st.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(st.message().find("obs_dim 8"), std::string::npos) << st.message();

  // A consistent envelope around an inconsistent payload.
  ReplayCheckpoint broken = table->ToCheckpoint();
  broken.mutable_agent()->mutable_reward()->RemoveLast();
  CheckpointEnvelope env;
  env.set_format(kReplayCheckpointFormat);
  env.set_payload(broken.SerializeAsString());
  env.set_checksum(col::Fnv1a64(env.payload()));
  st = RestoreCheckpoint(write("inconsistent.ckpt", env.SerializeAsString()), target.get());
  EXPECT_EQ(st.code(), StatusCode::kDataLoss);
  EXPECT_NE(st.message().find("agent block reward"), std::string::npos) << st.message();

  // Every refusal left the target as it was.
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(before, target->ToCheckpoint()));
}

TEST(Fnv1aTest, KnownVectors) {
  EXPECT_EQ(col::Fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(col::Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(col::Fnv1a64("foobar"), 0x85944171f73967e8ull);
}

}  // namespace
}  // namespace col::replay
