#include <gtest/gtest.h>

#include "replay/agent_buffer.h"
#include "replay/expert_buffer.h"
#include "tests/replay/test_util.h"

namespace col::replay {
namespace {

using testing::IndexedChunk;

RowSource Source(const TransitionChunk& c) {
  RowSource s;
  s.num_rows = c.num_steps();
  s.obs = c.obs().data();
  s.action = c.action().data();
  s.reward = c.reward().data();
  s.next_obs = c.next_obs().data();
  s.terminal = c.terminal().data();
  s.truncated = c.truncated().data();
  s.policy_version = c.policy_version();
  s.actor_id = c.actor_id();
  s.episode_id = c.episode_id();
  return s;
}

TEST(AgentBufferTest, EvictsOldestFirstAndKeepsIdsStable) {
  AgentBuffer buffer(8, 2, 10);
  uint64_t next_id = 1;
  // 4 chunks of 3 rows: rows 0..11 with ids 1..12; capacity 10 evicts ids 1 and 2.
  for (uint64_t c = 0; c < 4; ++c) {
    const TransitionChunk chunk = IndexedChunk(3, 3 * c);
    buffer.Append(Source(chunk), next_id);
    next_id += 3;
  }
  EXPECT_EQ(buffer.size(), 10);
  EXPECT_EQ(buffer.evicted(), 2u);
  for (int64_t i = 0; i < buffer.size(); ++i) {
    const int64_t slot = buffer.SlotAt(i);
    // Oldest first: the i-th row is global row i + 2, id i + 3.
    EXPECT_EQ(buffer.storage().item_id(slot), static_cast<uint64_t>(i + 3));
    EXPECT_FLOAT_EQ(buffer.storage().reward(slot), static_cast<float>(i + 2));
    EXPECT_EQ(buffer.Find(static_cast<uint64_t>(i + 3)), slot);
  }
  EXPECT_FALSE(buffer.Find(1).has_value());
  EXPECT_FALSE(buffer.Find(2).has_value());
  EXPECT_FALSE(buffer.Find(13).has_value());
  EXPECT_FALSE(buffer.Find(0).has_value());
}

TEST(AgentBufferTest, ChunkLargerThanCapacityKeepsItsNewestRows) {
  AgentBuffer buffer(8, 2, 4);
  const TransitionChunk chunk = IndexedChunk(7, 100);
  const AgentBuffer::Appended a = buffer.Append(Source(chunk), 1);
  EXPECT_EQ(a.skipped, 3);
  EXPECT_EQ(buffer.size(), 4);
  EXPECT_EQ(buffer.evicted(), 3u);
  for (int64_t i = 0; i < 4; ++i) {
    EXPECT_FLOAT_EQ(buffer.storage().reward(buffer.SlotAt(i)), static_cast<float>(103 + i));
    EXPECT_EQ(buffer.storage().item_id(buffer.SlotAt(i)), static_cast<uint64_t>(4 + i));
  }
}

TEST(AgentBufferTest, WrapsAcrossTheRingEnd) {
  AgentBuffer buffer(8, 2, 5);
  buffer.Append(Source(IndexedChunk(4, 0)), 1);
  buffer.Append(Source(IndexedChunk(3, 4)), 5);  // slots 4, 0, 1
  EXPECT_EQ(buffer.size(), 5);
  EXPECT_EQ(buffer.SlotAt(0), 2);
  std::vector<float> rewards;
  for (int64_t i = 0; i < 5; ++i) rewards.push_back(buffer.storage().reward(buffer.SlotAt(i)));
  EXPECT_EQ(rewards, (std::vector<float>{2, 3, 4, 5, 6}));
  EXPECT_EQ(buffer.storage().policy_version(buffer.SlotAt(4)), 7u);
}

TEST(ExpertBufferTest, OnlyGrowsAndFindsEveryId) {
  ExpertBuffer buffer(8, 2);
  uint64_t id = 1;
  for (uint64_t c = 0; c < 50; ++c) {
    buffer.Append(Source(IndexedChunk(37, 37 * c)), id);
    id += 37 + 5;  // gaps: agent inserts take ids in between
  }
  EXPECT_EQ(buffer.size(), 50 * 37);
  for (uint64_t c = 0; c < 50; ++c) {
    const uint64_t first = 1 + c * 42;
    ASSERT_EQ(buffer.Find(first), static_cast<int64_t>(c * 37));
    ASSERT_EQ(buffer.Find(first + 36), static_cast<int64_t>(c * 37 + 36));
    ASSERT_FALSE(buffer.Find(first + 37).has_value());
  }
  EXPECT_FLOAT_EQ(buffer.storage().reward(0), 0.0f);
  EXPECT_FLOAT_EQ(buffer.storage().reward(50 * 37 - 1), 50.0f * 37 - 1);
}

TEST(ReplayTableBuffersTest, ExpertItemsSurviveAnyNumberOfAgentInserts) {
  auto table = testing::MakeTable(testing::OpenConfig("uniform", 64));
  ASSERT_TRUE(table->InsertDemoEpisodes({testing::IndexedEpisode(10, 0)}).ok());
  for (uint64_t i = 0; i < 100; ++i) {
    ASSERT_TRUE(table->InsertChunk(IndexedChunk(16, 16 * i)).ok());
  }
  const ReplayStats s = table->Stats();
  EXPECT_EQ(s.expert_size(), 10u);
  EXPECT_EQ(s.agent_size(), 64u);
  EXPECT_EQ(s.evicted_total(), 1600u - 64u);
  auto batch = table->Sample(512, /*expert_only=*/true, std::chrono::milliseconds(0));
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  EXPECT_EQ(batch->CountExpert(), 512);
  testing::ExpectRowsConsistent(*batch);
  // Demonstration ids were assigned first: 1..10.
  for (uint64_t id : batch->item_id) EXPECT_LE(id, 10u);
}

}  // namespace
}  // namespace col::replay
