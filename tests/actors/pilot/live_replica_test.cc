// LiveReplica against a real lander episode streamed as an actor streams it
// (the heuristic flying): in lockstep from the reset, every observation equal;
// a pilot joining mid-episode waits for the next episode; a lost step loses
// sync until then; a streamed observation that differs is reported once.
#include "actors/pilot/live_replica.h"

#include <gtest/gtest.h>

#include <vector>

#include "envsim/environment.h"
#include "envsim/expert.h"

namespace col::pilot {
namespace {

using Event = LiveReplica::Event;

// The steps of one heuristic episode of `seed`, as col/actor_live carries them.
std::vector<LiveStep> Episode(uint64_t episode_id, uint64_t seed) {
  auto env = envsim::MakeEnvironment("lunar-lander-continuous");
  auto expert = envsim::MakeExpert("lunar-lander-continuous", "heuristic");
  EXPECT_TRUE(env.ok() && expert.ok());
  std::vector<float> obs(8), next(8), action(2);
  (*env)->Reset(seed, obs);
  (*expert)->Reset(seed);
  std::vector<LiveStep> steps;
  double ret = 0;
  for (uint32_t t = 0;; ++t) {
    (*expert)->Act(obs, action);
    const envsim::StepResult r = (*env)->Step(action, next);
    ret += r.reward;
    LiveStep s;
    s.set_episode_id(episode_id);
    s.set_step(t);
    s.set_seed(seed);
    s.mutable_obs()->Add(obs.begin(), obs.end());
    s.mutable_action()->Add(action.begin(), action.end());
    s.mutable_next_obs()->Add(next.begin(), next.end());
    s.set_reward(r.reward);
    s.set_terminal(r.terminated);
    s.set_truncated(r.truncated);
    s.set_episode_return(ret);
    steps.push_back(s);
    obs.swap(next);
    if (r.terminated || r.truncated) return steps;
  }
}

TEST(LiveReplicaTest, StepsInLockstepFromTheReset) {
  auto replica = LiveReplica::Create("lunar-lander-continuous");
  ASSERT_TRUE(replica.ok()) << replica.status().ToString();
  for (uint64_t e = 0; e < 2; ++e) {
    const auto steps = Episode(e, 40 + e);
    ASSERT_GT(steps.size(), 50u);
    EXPECT_EQ((*replica)->Observe(steps[0]), Event::kEpisodeStarted);
    for (size_t t = 1; t < steps.size(); ++t) {
      ASSERT_EQ((*replica)->Observe(steps[t]), Event::kStepped) << "episode " << e << " step " << t;
    }
    EXPECT_TRUE((*replica)->drawable());
    EXPECT_FALSE((*replica)->diverged());
    EXPECT_EQ((*replica)->max_error(), 0.0);
  }
}

TEST(LiveReplicaTest, JoiningMidEpisodeWaitsForTheNextEpisode) {
  auto replica = LiveReplica::Create("lunar-lander-continuous");
  ASSERT_TRUE(replica.ok());
  const auto first = Episode(3, 7), second = Episode(4, 8);
  EXPECT_EQ((*replica)->Observe(first[20]), Event::kJoinedMidEpisode);
  EXPECT_FALSE((*replica)->drawable());
  for (size_t t = 21; t < first.size(); ++t)
    EXPECT_EQ((*replica)->Observe(first[t]), Event::kWaiting);
  EXPECT_EQ((*replica)->Observe(second[0]), Event::kEpisodeStarted);
  EXPECT_TRUE((*replica)->drawable());
  for (size_t t = 1; t < second.size(); ++t)
    ASSERT_EQ((*replica)->Observe(second[t]), Event::kStepped);
}

TEST(LiveReplicaTest, ALostStepLosesSyncUntilTheNextEpisode) {
  auto replica = LiveReplica::Create("lunar-lander-continuous");
  ASSERT_TRUE(replica.ok());
  const auto first = Episode(0, 1), second = Episode(1, 2);
  for (size_t t = 0; t < 10; ++t) (*replica)->Observe(first[t]);
  EXPECT_EQ((*replica)->Observe(first[11]), Event::kLostStep);  // step 10 lost
  EXPECT_FALSE((*replica)->drawable());
  EXPECT_EQ((*replica)->Observe(first[12]), Event::kWaiting);
  EXPECT_EQ((*replica)->Observe(second[0]), Event::kEpisodeStarted);
  EXPECT_EQ((*replica)->Observe(second[1]), Event::kStepped);
}

TEST(LiveReplicaTest, ADifferentObservationIsReportedOnceAndStillDrawn) {
  auto replica = LiveReplica::Create("lunar-lander-continuous");
  ASSERT_TRUE(replica.ok());
  auto steps = Episode(0, 5);
  // The actor's env is not the replica's from step 30 on (another physics, say).
  for (size_t t = 30; t < steps.size(); ++t) steps[t].mutable_next_obs()->Set(0, 0.5f);
  for (size_t t = 0; t < 30; ++t) ASSERT_NE((*replica)->Observe(steps[t]), Event::kDiverged);
  EXPECT_EQ((*replica)->Observe(steps[30]), Event::kDiverged);
  EXPECT_TRUE((*replica)->diverged());
  EXPECT_GT((*replica)->max_error(), LiveReplica::kTolerance);
  EXPECT_EQ((*replica)->Observe(steps[31]), Event::kStepped);  // said once
  EXPECT_TRUE((*replica)->drawable());
  // The next episode starts clean.
  const auto next = Episode(1, 6);
  EXPECT_EQ((*replica)->Observe(next[0]), Event::kEpisodeStarted);
  EXPECT_FALSE((*replica)->diverged());
}

TEST(LiveReplicaTest, AReplicaThatEndsBeforeTheActorHasDiverged) {
  auto replica = LiveReplica::Create("lunar-lander-continuous");
  ASSERT_TRUE(replica.ok());
  auto steps = Episode(0, 9);
  // The actor's episode goes on where the replica's ends.
  steps.back().set_terminal(false);
  steps.back().set_truncated(false);
  LiveStep more = steps.back();
  more.set_step(more.step() + 1);
  for (size_t t = 0; t + 1 < steps.size(); ++t)
    ASSERT_NE((*replica)->Observe(steps[t]), Event::kDiverged);
  EXPECT_EQ((*replica)->Observe(steps.back()), Event::kDiverged);
  EXPECT_EQ((*replica)->Observe(more), Event::kWaiting);
  EXPECT_FALSE((*replica)->drawable());
}

}  // namespace
}  // namespace col::pilot
