#include "replay/validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "tests/replay/test_util.h"

namespace col::replay {
namespace {

using testing::IndexedChunk;

struct BadChunk {
  std::string reason;  // counter key
  std::string field;   // must appear in the message
  std::function<void(TransitionChunk*)> spoil;
};

TEST(ValidationTest, EachReasonIsRejectedWholeAndCountedAndGoodChunksStillGoIn) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<BadChunk> cases = {
      {"env_name", "env 'cartpole'",
       [](TransitionChunk* c) { c->mutable_env()->set_name("cartpole"); }},
      {"obs_dim", "obs_dim 6", [](TransitionChunk* c) { c->mutable_env()->set_obs_dim(6); }},
      {"action_dim", "action_dim 4",
       [](TransitionChunk* c) { c->mutable_env()->set_action_dim(4); }},
      {"num_steps", "num_steps 0", [](TransitionChunk* c) { c->set_num_steps(0); }},
      {"num_steps", "num_steps 5000", [](TransitionChunk* c) { c->set_num_steps(5000); }},
      {"obs_length", "obs has 31", [](TransitionChunk* c) { c->mutable_obs()->RemoveLast(); }},
      {"action_length", "action has 9", [](TransitionChunk* c) { c->add_action(0.f); }},
      {"reward_length", "reward has 3",
       [](TransitionChunk* c) { c->mutable_reward()->RemoveLast(); }},
      {"next_obs_length", "next_obs has 33", [](TransitionChunk* c) { c->add_next_obs(1.f); }},
      {"terminal_length", "terminal has 5", [](TransitionChunk* c) { c->add_terminal(true); }},
      {"truncated_length", "truncated has 3",
       [](TransitionChunk* c) { c->mutable_truncated()->RemoveLast(); }},
      {"step_policy_version_length", "step_policy_version has 2",
       [](TransitionChunk* c) {
         c->add_step_policy_version(1);
         c->add_step_policy_version(2);
       }},
      {"non_finite", "obs of step 2 [3] is nan", [=](TransitionChunk* c) { c->set_obs(19, nan); }},
      {"non_finite", "reward of step 1",
       [](TransitionChunk* c) { c->set_reward(1, std::numeric_limits<float>::infinity()); }},
      {"non_finite", "action of step 3", [=](TransitionChunk* c) { c->set_action(7, nan); }},
      {"non_finite", "next_obs of step 0",
       [=](TransitionChunk* c) { c->set_next_obs(0, -INFINITY); }},
      {"terminal_and_truncated", "step 2 is both",
       [](TransitionChunk* c) {
         c->set_terminal(2, true);
         c->set_truncated(2, true);
       }},
  };
  auto table = testing::MakeTable(testing::OpenConfig("uniform", 1000));
  std::map<std::string, uint64_t> expected;
  uint64_t good = 0;
  for (const BadChunk& bad : cases) {
    TransitionChunk chunk = IndexedChunk(4, 1000);
    bad.spoil(&chunk);
    const Status st = table->InsertChunk(chunk);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << bad.reason;
    EXPECT_NE(st.message().find(bad.field), std::string::npos)
        << bad.reason << ": " << st.message();
    ++expected[bad.reason];
    // A good chunk right after is accepted.
    ASSERT_TRUE(table->InsertChunk(IndexedChunk(4, good)).ok());
    good += 4;
  }
  const ReplayStats stats = table->Stats();
  EXPECT_EQ(stats.agent_size(), good);
  EXPECT_EQ(stats.inserts_total(), good);
  for (const auto& [reason, count] : expected) {
    ASSERT_TRUE(stats.rejected().contains(reason)) << reason;
    EXPECT_EQ(stats.rejected().at(reason), count) << reason;
  }
  EXPECT_EQ(stats.rejected_size(), static_cast<int>(expected.size()));
  // Only good data is stored: every sampled row is one of the good chunks'.
  auto batch = table->Sample(256, false, std::chrono::milliseconds(0));
  ASSERT_TRUE(batch.ok());
  testing::ExpectRowsConsistent(*batch);
  for (float r : batch->reward) EXPECT_LT(r, static_cast<float>(good));
}

TEST(ValidationTest, DemonstrationsAreCheckedAndALoadIsAllOrNothing) {
  auto table = testing::MakeTable(testing::OpenConfig("fixed_ratio", 1000));
  std::vector<DemoEpisode> episodes = {testing::IndexedEpisode(20, 0),
                                       testing::IndexedEpisode(20, 20)};
  episodes[1].mutable_next_obs()->RemoveLast();
  const Status st = table->InsertDemoEpisodes(episodes);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("episode 1 of 2"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("next_obs has 159"), std::string::npos) << st.message();
  EXPECT_EQ(table->Sizes().expert, 0);

  Demonstration demo;
  *demo.mutable_env() = LanderSpec();
  demo.set_source("human:pilot-3");
  *demo.mutable_episode() = testing::IndexedEpisode(5, 0);
  demo.mutable_env()->set_obs_dim(6);
  const Status wrong_env = table->InsertDemonstration(demo);
  EXPECT_NE(wrong_env.message().find("human:pilot-3"), std::string::npos);
  EXPECT_NE(wrong_env.message().find("obs_dim 6"), std::string::npos);
  demo.mutable_env()->set_obs_dim(8);
  EXPECT_TRUE(table->InsertDemonstration(demo).ok());
  const ReplayStats stats = table->Stats();
  EXPECT_EQ(stats.expert_size(), 5u);
  EXPECT_EQ(stats.expert_inserts_runtime(), 5u);
  EXPECT_EQ(stats.rejected().at("next_obs_length"), 1u);
  EXPECT_EQ(stats.rejected().at("obs_dim"), 1u);
}

}  // namespace
}  // namespace col::replay

namespace col::replay {
namespace {

// Finite but absurd values (issue 14: reward 3e38, action 1e9 poisoned a run)
// are rejected by the spec's action bounds and plausibility bounds, counted by
// reason, while values inside them still go in.
TEST(ValidationTest, ActionBoundsAndPlausibilityBoundsRejectAbsurdValues) {
  EnvSpec spec = LanderSpec();
  spec.set_obs_abs_max(2000.0f);  // IndexedChunk(4, 1000) has obs ~1000, reward 1000..1003
  spec.set_reward_abs_max(2000.0f);
  auto made = ReplayTable::Create(spec, testing::OpenConfig("uniform", 1000));
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  ReplayTable& table = **made;
  const std::vector<BadChunk> cases = {
      {"reward_implausible", "reward of step 1 [0]",
       [](TransitionChunk* c) { c->set_reward(1, 3e38f); }},
      {"reward_implausible", "reward of step 3",
       [](TransitionChunk* c) { c->set_reward(3, -2001.f); }},
      {"action_out_of_bounds", "action of step 2 [1] is 1000000000",
       [](TransitionChunk* c) { c->set_action(5, 1e9f); }},
      {"action_out_of_bounds", "outside [-1.000000, 1.000000]",
       [](TransitionChunk* c) { c->set_action(0, -1.01f); }},
      {"obs_implausible", "obs of step 0 [2] is 1000000",
       [](TransitionChunk* c) { c->set_obs(2, 1e6f); }},
      {"obs_implausible", "next_obs of step 3 [7]",
       [](TransitionChunk* c) { c->set_next_obs(31, -1e6f); }},
  };
  std::map<std::string, uint64_t> expected;
  for (const BadChunk& bad : cases) {
    TransitionChunk chunk = IndexedChunk(4, 1000);
    bad.spoil(&chunk);
    const Status st = table.InsertChunk(chunk);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << bad.reason;
    EXPECT_NE(st.message().find(bad.field), std::string::npos)
        << bad.reason << ": " << st.message();
    ++expected[bad.reason];
  }
  // Inside the bounds: an action at the edge plus less than the 0.1 % tolerance,
  // the largest plausible reward.
  TransitionChunk edge = IndexedChunk(4, 1000);
  edge.set_action(0, 1.0015f);
  edge.set_reward(0, -2000.0f);
  EXPECT_TRUE(table.InsertChunk(edge).ok());
  const ReplayStats stats = table.Stats();
  EXPECT_EQ(stats.agent_size(), 4u);
  for (const auto& [reason, count] : expected) {
    ASSERT_TRUE(stats.rejected().contains(reason)) << reason;
    EXPECT_EQ(stats.rejected().at(reason), count) << reason;
  }
  EXPECT_EQ(stats.rejected_size(), static_cast<int>(expected.size()));

  // Demonstrations pass the same checks.
  DemoEpisode absurd = testing::IndexedEpisode(10, 0);
  absurd.set_reward(4, 1e30f);
  std::string reason;
  const Status demo = ValidateDemoEpisode(spec, absurd, 1000, &reason);
  EXPECT_FALSE(demo.ok());
  EXPECT_EQ(reason, "reward_implausible") << demo.ToString();
}

// A spec without plausibility bounds (0) checks only finiteness and action bounds.
TEST(ValidationTest, ZeroBoundsMeanUnchecked) {
  auto table = testing::MakeTable(testing::OpenConfig("uniform", 1000));
  TransitionChunk big = IndexedChunk(4, 1000);
  big.set_reward(0, 3e38f);
  big.set_obs(0, 1e30f);
  EXPECT_TRUE(table->InsertChunk(big).ok());
  big = IndexedChunk(4, 2000);
  big.set_action(1, 2.0f);
  EXPECT_EQ(table->InsertChunk(big).code(), StatusCode::kInvalidArgument);
}

// A queue holds a Gaussian policy's samples, stored unclipped (DAPG): a sample a
// few std outside the bounds goes in, an absurd one does not. Every other
// selector keeps the clipped senders' 0.1 % tolerance.
TEST(ValidationTest, AQueueAcceptsUnclippedPolicySamplesButNotAbsurdOnes) {
  auto queue = testing::MakeTable(testing::OpenConfig("queue", 1000));
  TransitionChunk sample = IndexedChunk(4, 1000);
  sample.set_action(0, -3.5f);  // 2.5 std of a std-1 policy outside [-1, 1]
  EXPECT_TRUE(queue->InsertChunk(sample).ok());
  TransitionChunk absurd = IndexedChunk(4, 2000);
  absurd.set_action(1, 1e9f);
  EXPECT_EQ(queue->InsertChunk(absurd).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(queue->Stats().rejected().at("action_out_of_bounds"), 1u);

  auto uniform = testing::MakeTable(testing::OpenConfig("uniform", 1000));
  EXPECT_EQ(uniform->InsertChunk(sample).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace col::replay
