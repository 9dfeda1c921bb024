#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "tests/replay/test_util.h"

namespace col::replay {
namespace {

using std::chrono::milliseconds;
using testing::IndexedChunk;

TEST(ReplayTableTest, CreateRefusesBadSpecsAndConfigs) {
  EnvSpec spec = LanderSpec();
  spec.set_obs_dim(0);
  EXPECT_NE(ReplayTable::Create(spec, {}).status().message().find("obs_dim 0"), std::string::npos);
  ReplayTableConfig c;
  c.agent_capacity = 0;
  EXPECT_NE(ReplayTable::Create(LanderSpec(), c).status().message().find("agent_capacity"),
            std::string::npos);
  c = ReplayTableConfig();
  c.selector.name = "lifo";
  EXPECT_EQ(ReplayTable::Create(LanderSpec(), c).status().code(), StatusCode::kInvalidArgument);
}

TEST(ReplayTableTest, FixedRatioBatchesCarryTheStoredRows) {
  auto table = testing::MakeTable(testing::OpenConfig("fixed_ratio", 100000));
  ASSERT_TRUE(table->InsertDemoEpisodes({testing::IndexedEpisode(30, 0)}).ok());
  for (uint64_t i = 0; i < 10; ++i) ASSERT_TRUE(table->InsertChunk(IndexedChunk(64, 64 * i)).ok());
  for (int n : {512, 511, 1, 3}) {
    auto batch = table->Sample(n, false, milliseconds(0));
    ASSERT_TRUE(batch.ok()) << batch.status().ToString();
    EXPECT_EQ(batch->size, n);
    EXPECT_EQ(batch->CountExpert(), static_cast<int>(std::lround(0.25 * n)));
    testing::ExpectRowsConsistent(*batch);
    for (int r = 0; r < n; ++r) {
      const auto i = static_cast<size_t>(r);
      const float index = batch->obs[i * 8];
      // Ids: demonstrations 1..30, then agent rows 31.. in insertion order.
      if (batch->buffer[i] == BUFFER_EXPERT) {
        EXPECT_EQ(batch->item_id[i], static_cast<uint64_t>(index) + 1);
        EXPECT_FLOAT_EQ(batch->probability[i], 1.0f / 30);
        EXPECT_EQ(batch->policy_version[i], 0u);
      } else {
        EXPECT_EQ(batch->item_id[i], static_cast<uint64_t>(index) + 31);
        EXPECT_FLOAT_EQ(batch->probability[i], 1.0f / 640);
        EXPECT_EQ(batch->policy_version[i], 7u);
      }
      EXPECT_EQ(batch->weight[i], 1.0f);
    }
  }
  EXPECT_EQ(table->Sample(0, false, milliseconds(0)).status().code(), StatusCode::kInvalidArgument);
}

TEST(ReplayTableTest, PriorityUpdatesByIdStaleIdsAreCountedBadOnesRejected) {
  ReplayTableConfig config = testing::OpenConfig("prioritized", 8);
  config.selector.prioritized.alpha = 1.0;
  auto table = testing::MakeTable(config);
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(8, 0)).ok());  // ids 1..8
  std::vector<uint64_t> ids = {1, 2, 3, 4, 5, 6, 7, 8};
  std::vector<float> p = {0, 0, 0, 0, 0, 0, 0, 100};
  ASSERT_TRUE(table->UpdatePriorities(ids, p).ok());
  auto batch = table->Sample(64, false, milliseconds(0));
  ASSERT_TRUE(batch.ok());
  int top = 0;
  for (uint64_t id : batch->item_id) top += id == 8;
  EXPECT_GE(top, 63);  // others have probability ~1e-8 each
  // Evict ids 1..4; updating them is stale and changes nothing.
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(4, 8)).ok());
  ASSERT_TRUE(table
                  ->UpdatePriorities(std::vector<uint64_t>{1, 2, 3, 4, 8},
                                     std::vector<float>{5, 5, 5, 5, 100})
                  .ok());
  EXPECT_EQ(table->Stats().stale_priority_updates(), 4u);
  EXPECT_EQ(table->UpdatePriorities(std::vector<uint64_t>{8}, std::vector<float>{1, 2}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(table->UpdatePriorities(std::vector<uint64_t>{8}, std::vector<float>{-1}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(table->UpdatePriorities(std::vector<uint64_t>{8}, std::vector<float>{NAN}).code(),
            StatusCode::kInvalidArgument);
  const ReplayStats stats = table->Stats();
  EXPECT_EQ(stats.rejected().at("priority_length"), 1u);
  EXPECT_EQ(stats.rejected().at("priority_value"), 2u);
  // The proto form does the same.
  PriorityUpdate u;
  u.add_item_id(2);
  u.add_priority(1.0f);
  ASSERT_TRUE(table->UpdatePriorities(u).ok());
  EXPECT_EQ(table->Stats().stale_priority_updates(), 5u);
}

TEST(ReplayTableTest, PrioritizedDrawsTheWholeBatchFromOnePool) {
  auto table = testing::MakeTable(testing::OpenConfig("prioritized", 1000));
  ASSERT_TRUE(table->InsertDemoEpisodes({testing::IndexedEpisode(100, 0)}).ok());
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(300, 0)).ok());
  int expert = 0;
  const int batches = 200;
  for (int b = 0; b < batches; ++b) {
    auto batch = table->Sample(100, false, milliseconds(0));
    ASSERT_TRUE(batch.ok());
    testing::ExpectRowsConsistent(*batch);
    expert += batch->CountExpert();
  }
  // Equal priorities: expert share 100/400; stratified draws have no more
  // variance than Binomial(20000, 0.25), std 61.
  EXPECT_NEAR(expert, batches * 25, 5 * 61);
}

TEST(ReplayTableTest, QueueServesEachAgentItemOnceInOrder) {
  auto table = testing::MakeTable(testing::OpenConfig("queue", 1000));
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(10, 0)).ok());
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(10, 10)).ok());
  std::vector<float> seen;
  for (int b = 0; b < 4; ++b) {
    auto batch = table->Sample(5, false, milliseconds(0));
    ASSERT_TRUE(batch.ok());
    seen.insert(seen.end(), batch->reward.begin(), batch->reward.end());
  }
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_FLOAT_EQ(seen[i], static_cast<float>(i));
  const auto empty = table->Sample(5, false, milliseconds(0));
  EXPECT_EQ(empty.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(empty.status().message().find("0 unsampled"), std::string::npos);
}

TEST(ReplayTableTest, QueueBatchesCarryEachRowsActorAndEpisodeAndOthersDoNot) {
  auto table = testing::MakeTable(testing::OpenConfig("queue", 1000));
  // Two actors' chunks interleaved: actor 3's episode 40, actor 5's episode 7.
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(3, 40, /*actor=*/3, /*sequence=*/0)).ok());
  TransitionChunk other = IndexedChunk(2, 7, /*actor=*/5, /*sequence=*/0);
  ASSERT_TRUE(table->InsertChunk(other).ok());
  auto batch = table->Sample(5, false, milliseconds(0));
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  EXPECT_EQ(batch->actor_id, (std::vector<uint32_t>{3, 3, 3, 5, 5}));
  EXPECT_EQ(batch->episode_id, (std::vector<uint64_t>{40, 40, 40, 7, 7}));
  SampleBatch proto;
  BatchToProto(*batch, &proto);
  auto back = BatchFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->actor_id, batch->actor_id);
  EXPECT_EQ(back->episode_id, batch->episode_id);
  proto.mutable_episode_id()->RemoveLast();
  EXPECT_NE(BatchFromProto(proto).status().message().find("episode_id has 4"), std::string::npos);
  // Expert-only draws (pre-training) and the other selectors carry none.
  ASSERT_TRUE(table->InsertDemoEpisodes({testing::IndexedEpisode(10, 0)}).ok());
  auto expert = table->Sample(4, true, milliseconds(0));
  ASSERT_TRUE(expert.ok());
  EXPECT_TRUE(expert->actor_id.empty() && expert->episode_id.empty());
  auto uniform = testing::MakeTable(testing::OpenConfig("uniform", 1000));
  ASSERT_TRUE(uniform->InsertChunk(IndexedChunk(5, 0)).ok());
  auto drawn = uniform->Sample(4, false, milliseconds(0));
  ASSERT_TRUE(drawn.ok()) << drawn.status().ToString();
  EXPECT_TRUE(drawn->actor_id.empty() && drawn->episode_id.empty());
}

TEST(ReplayTableTest, ARetransmittedChunkIsRejectedAsDuplicateAndCountsStayConserved) {
  auto table = testing::MakeTable(testing::OpenConfig("fixed_ratio", 1000));
  TransitionChunk chunk = IndexedChunk(8, 0, /*actor=*/4, /*sequence=*/0);
  chunk.set_incarnation(0xabc);
  ASSERT_TRUE(table->InsertChunk(chunk).ok());
  const Status st = table->InsertChunk(chunk);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("retransmitted"), std::string::npos) << st.message();
  // The restarted actor: same actor id, episode and steps, a new incarnation.
  TransitionChunk restarted = chunk;
  restarted.set_incarnation(0xdef);
  EXPECT_TRUE(table->InsertChunk(restarted).ok());
  const ReplayStats s = table->Stats();
  EXPECT_EQ(s.inserts_total(), 16u);
  EXPECT_EQ(s.agent_size(), 16u);
  EXPECT_EQ(s.rejected().at("duplicate"), 1u);
  EXPECT_EQ(s.rejected().size(), 1u);
  // A checkpoint keeps the filter: the retransmit is still a duplicate after a restore.
  auto restored = testing::MakeTable(testing::OpenConfig("fixed_ratio", 1000));
  ASSERT_TRUE(restored->Restore(table->ToCheckpoint()).ok());
  EXPECT_EQ(restored->InsertChunk(chunk).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(restored->Stats().rejected().at("duplicate"), 2u);
}

TEST(ReplayTableTest, StatsCountSequenceGapsAndBatchConversionRoundTrips) {
  auto table = testing::MakeTable(testing::OpenConfig("fixed_ratio", 1000));
  ASSERT_TRUE(table->InsertDemoEpisodes({testing::IndexedEpisode(10, 0)}).ok());
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(4, 0, /*actor=*/1, /*sequence=*/0)).ok());
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(4, 4, 1, 3)).ok());  // 1 and 2 lost
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(4, 8, 2, 0)).ok());
  auto batch = table->Sample(16, false, milliseconds(0));
  ASSERT_TRUE(batch.ok());
  const ReplayStats s = table->Stats();
  EXPECT_EQ(s.chunk_sequence_gaps(), 2u);
  EXPECT_EQ(s.inserts_total(), 12u);
  EXPECT_EQ(s.samples_total(), 16u);
  EXPECT_EQ(s.batches_served(), 1u);
  EXPECT_EQ(s.agent_capacity(), 1000u);

  SampleBatch proto;
  BatchToProto(*batch, &proto);
  auto back = BatchFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->obs, batch->obs);
  EXPECT_EQ(back->action, batch->action);
  EXPECT_EQ(back->reward, batch->reward);
  EXPECT_EQ(back->next_obs, batch->next_obs);
  EXPECT_EQ(back->terminal, batch->terminal);
  EXPECT_EQ(back->truncated, batch->truncated);
  EXPECT_EQ(back->item_id, batch->item_id);
  EXPECT_EQ(back->buffer, batch->buffer);
  EXPECT_EQ(back->probability, batch->probability);
  EXPECT_EQ(back->weight, batch->weight);
  EXPECT_EQ(back->policy_version, batch->policy_version);
  EXPECT_EQ(back->CountExpert(), 4);
  proto.mutable_reward()->RemoveLast();
  EXPECT_NE(BatchFromProto(proto).status().message().find("reward has 15"), std::string::npos);
  SampleBatch error;
  error.set_error("rate limiter: waiting");
  EXPECT_EQ(BatchFromProto(error).status().code(), StatusCode::kUnavailable);
}

TEST(ReplayTableTest, AnswerEchoesTheRequestAndCarriesErrors) {
  auto table = testing::MakeTable(testing::OpenConfig("fixed_ratio", 1000));
  SampleRequest request;
  request.set_learner_id(3);
  request.set_request_id(77);
  request.set_batch_size(8);
  SampleBatch reply;
  table->Answer(request, &reply);  // empty replay, timeout 0
  EXPECT_EQ(reply.learner_id(), 3u);
  EXPECT_EQ(reply.request_id(), 77u);
  EXPECT_NE(reply.error().find("DEADLINE_EXCEEDED"), std::string::npos) << reply.error();
  EXPECT_EQ(reply.obs_size(), 0);
  ASSERT_TRUE(table->InsertDemoEpisodes({testing::IndexedEpisode(10, 0)}).ok());
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(10, 0)).ok());
  request.set_request_id(78);
  table->Answer(request, &reply);
  EXPECT_TRUE(reply.error().empty()) << reply.error();
  EXPECT_EQ(reply.request_id(), 78u);
  EXPECT_EQ(reply.batch_size(), 8u);
  EXPECT_EQ(reply.expert_size(), 10u);
  EXPECT_EQ(reply.agent_size(), 10u);
  EXPECT_EQ(reply.inserts_total(), 10u);
  auto batch = BatchFromProto(reply);
  ASSERT_TRUE(batch.ok());
  EXPECT_EQ(batch->CountExpert(), 2);
  testing::ExpectRowsConsistent(*batch);
}

}  // namespace
}  // namespace col::replay
