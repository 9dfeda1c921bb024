// OnPolicyEpisodes: two actors' interleaved rows come back as whole episodes in
// step order; rows of another policy version are dropped with their episode; a
// new expected version drops what was collected for the old one; a batch
// without episode keys (not the queue selector) or with expert rows is refused
// and changes nothing.
#include "learner/dapg/on_policy_episodes.h"

#include <gtest/gtest.h>

#include <vector>

namespace col::learner {
namespace {

constexpr int kObs = 2;
constexpr int kAct = 1;

struct Row {
  uint32_t actor;
  uint64_t episode;
  uint64_t version;
  float reward;  // also written into obs[0], to follow the row
  bool end = false;
};

Batch Rows(const std::vector<Row>& rows) {
  Batch b;
  b.Resize(static_cast<int>(rows.size()), kObs, kAct);
  b.actor_id.resize(rows.size());
  b.episode_id.resize(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    b.obs[i * kObs] = r.reward;
    b.obs[i * kObs + 1] = static_cast<float>(r.actor);
    b.next_obs[i * kObs] = r.reward + 0.5f;
    b.action[i] = -r.reward;
    b.reward[i] = r.reward;
    b.terminal[i] = r.end ? 1 : 0;
    b.truncated[i] = 0;
    b.item_id[i] = 100 + i;
    b.buffer[i] = BUFFER_AGENT;
    b.policy_version[i] = r.version;
    b.actor_id[i] = r.actor;
    b.episode_id[i] = r.episode;
  }
  return b;
}

TEST(OnPolicyEpisodesTest, InterleavedActorsComeBackAsWholeEpisodesInStepOrder) {
  OnPolicyEpisodes e(kObs, kAct);
  e.Expect(3);
  // Actor 0 episode 7: rewards 1, 2, 3; actor 1 episode 7: 10, 11 (ends first).
  ASSERT_TRUE(e.Add(Rows({{0, 7, 3, 1}, {1, 7, 3, 10}, {0, 7, 3, 2}})).ok());
  EXPECT_EQ(e.complete(), 0);
  EXPECT_EQ(e.in_progress(), 2);
  ASSERT_TRUE(e.Add(Rows({{1, 7, 3, 11, true}, {0, 7, 3, 3, true}, {0, 8, 3, 20}})).ok());
  EXPECT_EQ(e.complete(), 2);
  EXPECT_EQ(e.complete_steps(), 5u);
  EXPECT_EQ(e.in_progress(), 1);

  const Batch b = e.Take(2);
  ASSERT_EQ(b.size, 5);
  EXPECT_EQ(b.reward, (std::vector<float>{10, 11, 1, 2, 3}));  // in the order they ended
  EXPECT_EQ(b.terminal, (std::vector<uint8_t>{0, 1, 0, 0, 1}));
  EXPECT_EQ(b.actor_id, (std::vector<uint32_t>{1, 1, 0, 0, 0}));
  ASSERT_EQ(b.obs.size(), 10u);
  EXPECT_EQ(b.obs[2 * kObs], 1.0f);  // each row's obs moved with it
  EXPECT_EQ(b.next_obs[4 * kObs], 3.5f);
  EXPECT_EQ(b.action[1], -11.0f);
  EXPECT_EQ(b.CountExpert(), 0);
  EXPECT_EQ(e.complete(), 0);
  EXPECT_EQ(e.complete_steps(), 0u);
  EXPECT_EQ(e.dropped_rows(), 0u);
}

TEST(OnPolicyEpisodesTest, ARowOfAnotherVersionDropsItsEpisode) {
  OnPolicyEpisodes e(kObs, kAct);
  e.Expect(5);
  // Actor 0's episode 1 has an older row in the middle: not one policy's episode.
  ASSERT_TRUE(
      e.Add(Rows({{0, 1, 5, 1}, {0, 1, 4, 2}, {0, 1, 5, 3, true}, {1, 2, 5, 4, true}})).ok());
  // Episode 1 is dropped whole: the row before the old one, the old one and the
  // one after it (of the right version, but not of an episode acted by it from
  // its start).
  EXPECT_EQ(e.dropped_rows(), 3u);
  ASSERT_EQ(e.complete(), 1);
  EXPECT_EQ(e.Take(1).reward, (std::vector<float>{4}));
  // Its episode ended, so the key is free again (an actor restarted with the same
  // ids): a new whole episode under it counts.
  ASSERT_TRUE(e.Add(Rows({{0, 1, 5, 9, true}})).ok());
  EXPECT_EQ(e.complete(), 1);
  // Rows of older versions on their own are dropped and counted.
  ASSERT_TRUE(e.Add(Rows({{2, 9, 1, 7}, {2, 9, 1, 8, true}})).ok());
  EXPECT_EQ(e.dropped_rows(), 5u);
  EXPECT_EQ(e.complete(), 1);
}

TEST(OnPolicyEpisodesTest, ANewVersionDropsWhatWasCollectedForTheOld) {
  OnPolicyEpisodes e(kObs, kAct);
  e.Expect(1);
  ASSERT_TRUE(e.Add(Rows({{0, 0, 1, 1, true}, {1, 0, 1, 2}, {1, 0, 1, 3}})).ok());
  ASSERT_EQ(e.complete(), 1);
  e.Expect(2);
  EXPECT_EQ(e.expected(), 2u);
  EXPECT_EQ(e.complete(), 0);
  EXPECT_EQ(e.in_progress(), 0);
  EXPECT_EQ(e.dropped_rows(), 3u);
  // Actor 1's episode 0 goes on under version 1 (it started with it): dropped to
  // its end, even a row of the new version (which the actor never sends).
  ASSERT_TRUE(e.Add(Rows({{1, 0, 1, 4}, {1, 0, 2, 4, true}, {1, 1, 2, 5, true}})).ok());
  EXPECT_EQ(e.dropped_rows(), 5u);
  ASSERT_EQ(e.complete(), 1);
  EXPECT_EQ(e.Take(1).reward, (std::vector<float>{5}));
  // Expecting the same version again keeps everything.
  ASSERT_TRUE(e.Add(Rows({{0, 3, 2, 6, true}})).ok());
  e.Expect(2);
  EXPECT_EQ(e.complete(), 1);
}

TEST(OnPolicyEpisodesTest, ABatchWithoutEpisodeKeysOrWithExpertRowsIsRefused) {
  OnPolicyEpisodes e(kObs, kAct);
  e.Expect(1);
  Batch no_keys = Rows({{0, 0, 1, 1, true}});
  no_keys.actor_id.clear();
  no_keys.episode_id.clear();
  const Status refused = e.Add(no_keys);
  EXPECT_EQ(refused.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.message().find("--selector queue"), std::string::npos) << refused.ToString();

  Batch expert = Rows({{0, 0, 1, 1, true}, {0, 1, 1, 2, true}});
  expert.buffer[1] = BUFFER_EXPERT;
  EXPECT_EQ(e.Add(expert).code(), StatusCode::kInvalidArgument);

  Batch wide = Rows({{0, 0, 1, 1, true}});
  wide.obs_dim = kObs + 1;
  EXPECT_EQ(e.Add(wide).code(), StatusCode::kInvalidArgument);

  EXPECT_EQ(e.complete(), 0);
  EXPECT_EQ(e.in_progress(), 0);
  EXPECT_EQ(e.dropped_rows(), 0u);
}

}  // namespace
}  // namespace col::learner
