#include "actors/adder.h"

#include <gtest/gtest.h>

#include <vector>

namespace col::actors {
namespace {

EnvironmentSpec Spec() {
  EnvironmentSpec s;
  s.name = "test-env";
  s.obs_dim = 3;
  s.action_dim = 2;
  s.action_low = {-1, -1};
  s.action_high = {1, 1};
  s.max_episode_steps = 100;
  return s;
}

struct Recorder {
  std::vector<TransitionChunk> chunks;
  ChunkAdder::Sink Sink() {
    return [this](TransitionChunk&& c) {
      chunks.push_back(std::move(c));
      return Status::Ok();
    };
  }
};

Status AddSteps(ChunkAdder& adder, int slot, uint64_t episode, int n, bool end_terminal,
                uint64_t version = 1) {
  std::vector<float> obs(3), next(3), act(2);
  for (int i = 0; i < n; ++i) {
    obs = {float(i), float(slot), float(episode)};
    next = {float(i + 1), float(slot), float(episode)};
    act = {0.1f * i, -0.1f * i};
    Step s{obs, act, float(i), next, end_terminal && i == n - 1, false, version};
    COL_RETURN_IF_ERROR(adder.Add(slot, episode, s));
  }
  return Status::Ok();
}

TEST(ChunkAdderTest, StampsItsIncarnationOnEveryChunk) {
  const uint64_t a = NewIncarnation(), b = NewIncarnation();
  EXPECT_NE(a, 0u);
  EXPECT_NE(a, b);  // two processes (or a restart) draw different nonces
  Recorder rec;
  ChunkAdder adder(7, Spec(), 2, AdderConfig{.chunk_steps = 4, .incarnation = a}, rec.Sink());
  ASSERT_TRUE(AddSteps(adder, 0, 1, 6, /*end_terminal=*/true).ok());
  ASSERT_TRUE(AddSteps(adder, 1, 2, 3, /*end_terminal=*/true).ok());
  ASSERT_EQ(rec.chunks.size(), 3u);
  for (const auto& c : rec.chunks) EXPECT_EQ(c.incarnation(), a);
}

TEST(ChunkAdderTest, SplitsEpisodesIntoFullChunksAndSendsTheRestAtTheEnd) {
  Recorder rec;
  ChunkAdder adder(7, Spec(), 1, AdderConfig{.chunk_steps = 4}, rec.Sink());
  ASSERT_TRUE(AddSteps(adder, 0, 5, 10, /*end_terminal=*/true).ok());
  ASSERT_EQ(rec.chunks.size(), 3u);  // 4 + 4 + 2
  EXPECT_EQ(rec.chunks[0].num_steps(), 4u);
  EXPECT_EQ(rec.chunks[2].num_steps(), 2u);
  EXPECT_EQ(rec.chunks[1].first_step(), 4u);
  EXPECT_EQ(rec.chunks[2].first_step(), 8u);
  for (uint64_t i = 0; i < rec.chunks.size(); ++i) {
    const auto& c = rec.chunks[i];
    EXPECT_EQ(c.sequence(), i);
    EXPECT_EQ(c.actor_id(), 7u);
    EXPECT_EQ(c.episode_id(), 5u);
    EXPECT_EQ(c.env().obs_dim(), 3u);
    EXPECT_EQ(c.obs_size(), static_cast<int>(3 * c.num_steps()));
    EXPECT_EQ(c.action_size(), static_cast<int>(2 * c.num_steps()));
    EXPECT_EQ(c.terminal_size(), static_cast<int>(c.num_steps()));
  }
  EXPECT_TRUE(rec.chunks[2].terminal(1));
  EXPECT_FALSE(rec.chunks[2].terminal(0));
  EXPECT_FLOAT_EQ(rec.chunks[1].obs(0), 4.0f);  // step 4's obs[0] == 4
  EXPECT_EQ(adder.steps_sent(), 10u);
  // Each chunk says how many steps were sent before it (the replay's credit count).
  EXPECT_EQ(rec.chunks[0].steps_before(), 0u);
  EXPECT_EQ(rec.chunks[1].steps_before(), 4u);
  EXPECT_EQ(rec.chunks[2].steps_before(), 8u);
}

TEST(ChunkAdderTest, SlotsKeepSeparateChunksAndFlushSendsPartials) {
  Recorder rec;
  ChunkAdder adder(1, Spec(), 2, AdderConfig{.chunk_steps = 8}, rec.Sink());
  ASSERT_TRUE(AddSteps(adder, 0, 1, 3, false).ok());
  ASSERT_TRUE(AddSteps(adder, 1, 9, 2, false).ok());
  EXPECT_TRUE(rec.chunks.empty());
  ASSERT_TRUE(adder.Flush().ok());
  ASSERT_EQ(rec.chunks.size(), 2u);
  EXPECT_EQ(rec.chunks[0].episode_id(), 1u);
  EXPECT_EQ(rec.chunks[0].num_steps(), 3u);
  EXPECT_EQ(rec.chunks[1].episode_id(), 9u);
  EXPECT_EQ(rec.chunks[1].num_steps(), 2u);
  // The episode in slot 0 continues after the flush with the right step index.
  ASSERT_TRUE(AddSteps(adder, 0, 1, 1, true).ok());
  EXPECT_EQ(rec.chunks.back().first_step(), 3u);
}

TEST(ChunkAdderTest, FlushIfDueSendsOnlyOldChunks) {
  Recorder rec;
  ChunkAdder adder(1, Spec(), 1,
                   AdderConfig{.chunk_steps = 8, .flush_period = std::chrono::milliseconds(100)},
                   rec.Sink());
  ASSERT_TRUE(AddSteps(adder, 0, 1, 2, false).ok());
  const auto now = std::chrono::steady_clock::now();
  ASSERT_TRUE(adder.FlushIfDue(now).ok());
  EXPECT_TRUE(rec.chunks.empty());
  ASSERT_TRUE(adder.FlushIfDue(now + std::chrono::seconds(1)).ok());
  EXPECT_EQ(rec.chunks.size(), 1u);
}

TEST(ChunkAdderTest, MixedPolicyVersionsAreRecordedPerStep) {
  Recorder rec;
  ChunkAdder adder(1, Spec(), 1, AdderConfig{.chunk_steps = 8}, rec.Sink());
  ASSERT_TRUE(AddSteps(adder, 0, 1, 2, false, /*version=*/3).ok());
  ASSERT_TRUE(AddSteps(adder, 0, 1, 1, true, /*version=*/4).ok());
  ASSERT_EQ(rec.chunks.size(), 1u);
  const auto& c = rec.chunks[0];
  EXPECT_EQ(c.policy_version(), 3u);
  ASSERT_EQ(c.step_policy_version_size(), 3);
  EXPECT_EQ(c.step_policy_version(0), 3u);
  EXPECT_EQ(c.step_policy_version(2), 4u);
}

TEST(ChunkAdderTest, UniformVersionLeavesPerStepVersionsEmpty) {
  Recorder rec;
  ChunkAdder adder(1, Spec(), 1, AdderConfig{.chunk_steps = 8}, rec.Sink());
  ASSERT_TRUE(AddSteps(adder, 0, 1, 3, true, 2).ok());
  ASSERT_EQ(rec.chunks.size(), 1u);
  EXPECT_EQ(rec.chunks[0].step_policy_version_size(), 0);
}

TEST(ChunkAdderTest, SkippedStepsSendTheOpenChunkAndKeepTheEpisodesStepIndices) {
  Recorder rec;
  ChunkAdder adder(1, Spec(), 1, AdderConfig{.chunk_steps = 8}, rec.Sink());
  ASSERT_TRUE(AddSteps(adder, 0, 5, 3, false).ok());
  uint32_t index = 99;
  ASSERT_TRUE(adder.Skip(0, 5, &index).ok());  // a pilot's step
  EXPECT_EQ(index, 3u);
  ASSERT_EQ(rec.chunks.size(), 1u) << "the steps before the skipped one went out";
  EXPECT_EQ(rec.chunks[0].num_steps(), 3u);
  ASSERT_TRUE(adder.Skip(0, 5, &index).ok());
  EXPECT_EQ(index, 4u);
  EXPECT_EQ(rec.chunks.size(), 1u) << "nothing open: nothing sent";
  ASSERT_TRUE(AddSteps(adder, 0, 5, 2, true).ok());
  ASSERT_EQ(rec.chunks.size(), 2u);
  EXPECT_EQ(rec.chunks[1].first_step(), 5u) << "after the two skipped steps";
  EXPECT_EQ(rec.chunks[1].sequence(), 1u) << "sequences stay contiguous";
  // A new episode that starts with a skipped step, then one the policy drives.
  ASSERT_TRUE(adder.Skip(0, 6, &index).ok());
  EXPECT_EQ(index, 0u);
  ASSERT_TRUE(AddSteps(adder, 0, 6, 1, true).ok());
  ASSERT_EQ(rec.chunks.size(), 3u);
  EXPECT_EQ(rec.chunks[2].episode_id(), 6u);
  EXPECT_EQ(rec.chunks[2].first_step(), 1u);
  // An episode that ends on a skipped step: the next episode counts from 0.
  ASSERT_TRUE(adder.Skip(0, 7, &index).ok());
  ASSERT_TRUE(AddSteps(adder, 0, 8, 1, false).ok());
  ASSERT_TRUE(adder.Flush().ok());
  EXPECT_EQ(rec.chunks.back().episode_id(), 8u);
  EXPECT_EQ(rec.chunks.back().first_step(), 0u);
  EXPECT_EQ(adder.steps_added(), 7u) << "skipped steps are not the agent buffer's";
}

TEST(ChunkAdderTest, SinkErrorsPropagate) {
  ChunkAdder adder(1, Spec(), 1, AdderConfig{.chunk_steps = 1},
                   [](TransitionChunk&&) { return Unavailable("replay not reachable"); });
  Status s = AddSteps(adder, 0, 1, 1, false);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
}

}  // namespace
}  // namespace col::actors
