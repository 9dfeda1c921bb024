#include "learner/col/col_learner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "learner/nn/limits.h"
#include "learner/nn/mlp.h"
#include "learner/nn/policy.h"
#include "learner/nn/snapshot.h"
#include "tests/learner/test_util.h"

namespace col::learner {
namespace {

using testing::MakeBatch;

constexpr int kObs = 4;
constexpr int kAct = 2;

CoLConfig SmallConfig() {
  CoLConfig c;
  c.actor_hidden = {16, 16};
  c.critic_hidden = {16, 16};
  c.batch_size = 32;
  return c;
}

std::unique_ptr<CoLLearner> MakeLearner(const CoLConfig& c) {
  auto r = CoLLearner::Create(c, kObs, kAct);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return std::move(r).value();
}

// pi(s_i) for every row, through the published actor snapshot.
std::vector<float> PolicyActions(const CoLLearner& learner, const Batch& b) {
  auto policy = nn::PolicyNetwork::FromSnapshot(learner.ActorSnapshot());
  EXPECT_TRUE(policy.ok());
  std::vector<float> out(b.action.size());
  for (int i = 0; i < b.size; ++i) {
    (*policy)->Act(std::span<const float>(b.obs).subspan(static_cast<size_t>(i * kObs), kObs),
                   std::span<float>(out).subspan(static_cast<size_t>(i * kAct), kAct));
  }
  return out;
}

TEST(CoLConfigTest, DefaultsAreTheAppendix) {
  const CoLConfig c;
  EXPECT_EQ(c.lambda_q1, 1.0f);
  EXPECT_EQ(c.lambda_bc, 1.0f);
  EXPECT_EQ(c.lambda_a, 1.0f);
  EXPECT_EQ(c.lambda_l2q, 1e-5f);
  EXPECT_EQ(c.lambda_l2pi, 1e-5f);
  EXPECT_EQ(c.batch_size, 512);
  EXPECT_EQ(c.actor_lr, 1e-3f);
  EXPECT_EQ(c.critic_lr, 1e-4f);
  EXPECT_EQ(c.gamma, 0.99f);
  EXPECT_EQ(c.tau, 0.001f);
  EXPECT_EQ(c.actor_hidden, (std::vector<int>{128, 128, 128}));
  EXPECT_EQ(c.pretrain_steps, 20000);
  EXPECT_EQ(c.updates_per_env_step, 0.5);
  EXPECT_FALSE(c.truncation_as_terminal);
  EXPECT_FALSE(c.bc_on_whole_batch);
}

TEST(CoLConfigTest, Variants) {
  for (const char* name : {"col", "col-pt", "col-bc", "col-per", "bc-ddpg", "ddpg", "bc"}) {
    const auto c = VariantConfig(name);
    ASSERT_TRUE(c.ok()) << name;
    EXPECT_TRUE(ValidateConfig(*c).ok()) << name;
    EXPECT_EQ(c->variant, name);
  }
  EXPECT_EQ(VariantConfig("col-pt")->pretrain_steps, 0);
  EXPECT_EQ(VariantConfig("col-bc")->lambda_bc, 0.0f);
  EXPECT_TRUE(VariantConfig("col-per")->prioritized_replay);
  const CoLConfig ddpg = *VariantConfig("ddpg");
  EXPECT_EQ(ddpg.actor_hidden, (std::vector<int>{400, 300}));
  EXPECT_EQ(ddpg.batch_size, 64);
  EXPECT_EQ(ddpg.actor_lr, 1e-4f);
  EXPECT_EQ(ddpg.critic_lr, 1e-3f);
  EXPECT_EQ(ddpg.lambda_bc, 0.0f);
  EXPECT_EQ(VariantConfig("bc-ddpg")->pretrain_loss, PhaseLoss::kBc);
  EXPECT_EQ(VariantConfig("bc")->train_loss, PhaseLoss::kNone);
  const auto unknown = VariantConfig("dqn");
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("dqn"), std::string::npos);
}

TEST(CoLConfigTest, ValidationNamesTheField) {
  CoLConfig c;
  c.tau = 0.0f;
  Status s = ValidateConfig(c);
  EXPECT_NE(s.message().find("tau"), std::string::npos) << s.ToString();
  c = CoLConfig();
  c.critic_lr = -1.0f;
  s = ValidateConfig(c);
  EXPECT_NE(s.message().find("critic_lr"), std::string::npos) << s.ToString();
  EXPECT_FALSE(CoLLearner::Create(c, kObs, kAct).ok());
  EXPECT_FALSE(CoLLearner::Create(CoLConfig(), 0, kAct).ok());
}

TEST(CoLConfigTest, AHiddenLayerTooWideToAllocateIsRefusedBeforeAllocating) {
  CoLConfig c;
  c.actor_hidden = {100000, 100000};  // ~4e10 bytes of weights: was std::bad_alloc
  Status s = ValidateConfig(c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("actor_hidden"), std::string::npos) << s.ToString();
  EXPECT_NE(s.message().find("100000"), std::string::npos) << s.ToString();
  EXPECT_FALSE(CoLLearner::Create(c, kObs, kAct).ok());
  c.actor_hidden = {nn::kMaxHiddenWidth};
  EXPECT_TRUE(ValidateConfig(c).ok());
}

TEST(CoLLearnerTest, RejectsMalformedBatchesWithoutChangingState) {
  auto learner = MakeLearner(SmallConfig());
  UpdateStats stats;
  Batch wrong_dims = MakeBatch(8, kObs + 1, kAct, 2, 1);
  Status s = learner->Update(wrong_dims, Phase::kTrain, &stats);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("obs_dim"), std::string::npos) << s.ToString();

  Batch short_reward = MakeBatch(8, kObs, kAct, 2, 1);
  short_reward.reward.pop_back();
  s = learner->Update(short_reward, Phase::kTrain, &stats);
  EXPECT_NE(s.message().find("reward"), std::string::npos) << s.ToString();

  Batch bad_weight = MakeBatch(8, kObs, kAct, 2, 1);
  bad_weight.weight.resize(3);
  EXPECT_FALSE(learner->Update(bad_weight, Phase::kTrain, &stats).ok());
  EXPECT_EQ(learner->learner_step(), 0u);
}

TEST(CoLLearnerTest, StatsMatchTheirDefinitions) {
  CoLConfig c = SmallConfig();
  auto learner = MakeLearner(c);
  Batch b = MakeBatch(16, kObs, kAct, 4, 2);
  for (int i = 0; i < b.size; ++i)
    b.weight[static_cast<size_t>(i)] = 0.1f * static_cast<float>(i + 1);
  const std::vector<float> pi = PolicyActions(*learner, b);
  UpdateStats stats;
  ASSERT_TRUE(learner->Update(b, Phase::kTrain, &stats).ok());
  EXPECT_EQ(stats.expert_count, 4);
  ASSERT_EQ(stats.td_error.size(), 16u);
  double q1 = 0;
  for (int i = 0; i < 16; ++i) {
    const auto ui = static_cast<size_t>(i);
    q1 += b.weight[ui] * stats.td_error[ui] * stats.td_error[ui];
  }
  EXPECT_NEAR(stats.loss_q, q1 / 16, 1e-6);
  double bc = 0;  // expert rows only
  for (size_t j = 0; j < 4 * kAct; ++j) bc += (pi[j] - b.action[j]) * (pi[j] - b.action[j]);
  EXPECT_NEAR(stats.loss_bc, bc / (4 * kAct), 1e-5);
  EXPECT_EQ(learner->learner_step(), 1u);

  // Whole-batch BC (the authors' code) averages over every row.
  c.bc_on_whole_batch = true;
  c.use_importance_weights = false;
  auto whole = MakeLearner(c);
  ASSERT_TRUE(whole->Update(b, Phase::kTrain, &stats).ok());
  double bc_all = 0, q1_unweighted = 0;
  for (size_t j = 0; j < b.action.size(); ++j)
    bc_all += (pi[j] - b.action[j]) * (pi[j] - b.action[j]);
  for (float td : stats.td_error) q1_unweighted += td * td;
  EXPECT_NEAR(stats.loss_bc, bc_all / static_cast<double>(b.action.size()), 1e-5);
  EXPECT_NEAR(stats.loss_q, q1_unweighted / 16, 1e-6);
}

// InitialValue is the critic's Q(s, pi(s)) in the env's reward units: rebuilt here
// from the checkpoint's actor and critic, after a few updates moved both.
TEST(CoLLearnerTest, InitialValueIsTheCriticsQOfThePolicysActionInRewardUnits) {
  CoLConfig c = SmallConfig();
  c.reward_scale = 0.25f;
  auto learner = MakeLearner(c);
  const Batch b = MakeBatch(32, kObs, kAct, 8, 5);
  UpdateStats stats;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(learner->Update(b, Phase::kTrain, &stats).ok());
  LearnerCheckpoint ckpt;
  learner->SaveCheckpoint(&ckpt);
  nn::Mlp actor(nn::MlpSpec{.input_dim = kObs,
                            .hidden = c.actor_hidden,
                            .output_dim = kAct,
                            .hidden_activation = c.hidden_activation,
                            .output_activation = nn::Activation::kTanh});
  nn::Mlp critic(
      nn::MlpSpec{.input_dim = kObs,
                  .hidden = c.critic_hidden,
                  .output_dim = 1,
                  .hidden_activation = c.hidden_activation,
                  .side_input_dim = kAct,
                  .side_input_layer = c.critic_action_join == CriticActionJoin::kInput ? 0 : 1});
  ASSERT_TRUE(nn::FromSnapshot(ckpt.actor(), "actor", &actor).ok());
  ASSERT_TRUE(nn::FromSnapshot(ckpt.critic(), "critic", &critic).ok());
  for (int row = 0; row < 4; ++row) {
    const std::span<const float> s0(b.obs.data() + row * kObs, kObs);
    const nn::Matrix x = Eigen::Map<const nn::Matrix>(s0.data(), kObs, 1);
    nn::MlpTape at, ct;
    const nn::Matrix a = actor.Forward(x, nn::Matrix(), &at);
    const double q = critic.Forward(x, a, &ct)(0, 0);
    const std::optional<double> v = learner->InitialValue(s0);
    ASSERT_TRUE(v.has_value());
    EXPECT_NEAR(*v, q / 0.25, 1e-5 * std::max(1.0, std::fabs(q / 0.25))) << "row " << row;
  }
  // Nothing to say about an observation of the wrong size or a non-finite one.
  EXPECT_FALSE(learner->InitialValue(std::vector<float>(kObs + 1, 0.0f)).has_value());
  std::vector<float> bad(b.obs.begin(), b.obs.begin() + kObs);
  bad[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(learner->InitialValue(bad).has_value());
}

TEST(CoLLearnerTest, TruncationBootstrapsUnlessConfiguredAsTerminal) {
  CoLConfig c = SmallConfig();
  c.reward_scale = 0.01f;
  Batch b = MakeBatch(1, kObs, kAct, 0, 3);
  b.reward[0] = 50.0f;
  // y = r exactly at a terminal: td + Q(s, a) = reward_scale * r.
  b.terminal[0] = 1;
  UpdateStats stats;
  ASSERT_TRUE(MakeLearner(c)->Update(b, Phase::kTrain, &stats).ok());
  EXPECT_NEAR(stats.td_error[0] + stats.q_mean, 0.5, 1e-6);

  b.terminal[0] = 0;
  b.truncated[0] = 1;
  ASSERT_TRUE(MakeLearner(c)->Update(b, Phase::kTrain, &stats).ok());
  const double bootstrapped = stats.td_error[0] + stats.q_mean;
  EXPECT_GT(std::abs(bootstrapped - 0.5), 1e-5);  // gamma * Q'(s', pi'(s')) is added

  c.truncation_as_terminal = true;
  ASSERT_TRUE(MakeLearner(c)->Update(b, Phase::kTrain, &stats).ok());
  EXPECT_NEAR(stats.td_error[0] + stats.q_mean, 0.5, 1e-6);
}

TEST(CoLLearnerTest, ObservationClippingEqualsPreClippedInput) {
  CoLConfig c = SmallConfig();
  c.obs_clip = 0.5f;
  Batch raw = MakeBatch(8, kObs, kAct, 2, 4);
  Batch clipped = raw;
  for (auto* v : {&clipped.obs, &clipped.next_obs}) {
    for (float& x : *v) x = std::clamp(x, -0.5f, 0.5f);
  }
  auto a = MakeLearner(c);
  c.obs_clip = 0.0f;
  auto b = MakeLearner(c);
  UpdateStats sa, sb;
  ASSERT_TRUE(a->Update(raw, Phase::kTrain, &sa).ok());
  ASSERT_TRUE(b->Update(clipped, Phase::kTrain, &sb).ok());
  EXPECT_EQ(sa.td_error, sb.td_error);
  // The same weights; a's snapshot also tells the actors to clip as it did.
  WeightSnapshot wa = a->ActorSnapshot();
  const WeightSnapshot wb = b->ActorSnapshot();
  EXPECT_EQ(wa.obs_clip(), 0.5f);
  EXPECT_EQ(wb.obs_clip(), 0.0f);
  wa.set_obs_clip(0.0f);
  EXPECT_EQ(wa.SerializeAsString(), wb.SerializeAsString());
  UpdateStats sc;
  auto unclipped = MakeLearner(c);
  ASSERT_TRUE(unclipped->Update(raw, Phase::kTrain, &sc).ok());
  EXPECT_NE(sc.td_error, sa.td_error);
}

// The one policy path: acting applies the learner's obs_clip, so a policy acts on
// a raw observation exactly as the learner's networks saw it in training.
TEST(CoLLearnerTest, ActingClipsObservationsAsTrainingDid) {
  CoLConfig c = SmallConfig();
  c.obs_clip = 0.5f;
  auto learner = MakeLearner(c);
  UpdateStats stats;
  ASSERT_TRUE(learner->Update(MakeBatch(8, kObs, kAct, 2, 4), Phase::kTrain, &stats).ok());
  const WeightSnapshot clipping = learner->ActorSnapshot();
  WeightSnapshot plain = clipping;
  plain.set_obs_clip(0.0f);
  auto acting = nn::PolicyNetwork::FromSnapshot(clipping);
  auto reference = nn::PolicyNetwork::FromSnapshot(plain);
  ASSERT_TRUE(acting.ok() && reference.ok());
  std::vector<float> raw(kObs), clipped(kObs), a(kAct), b(kAct), d(kAct);
  for (int i = 0; i < kObs; ++i) {
    raw[static_cast<size_t>(i)] = (i % 2 == 0 ? 3.0f : -2.0f) * static_cast<float>(i + 1);
    clipped[static_cast<size_t>(i)] = std::clamp(raw[static_cast<size_t>(i)], -0.5f, 0.5f);
  }
  (*acting)->Act(raw, a);
  (*reference)->Act(clipped, b);
  EXPECT_EQ(a, b);
  (*reference)->Act(raw, d);
  EXPECT_NE(a, d) << "the raw observation is far outside the clip: the unclipped action differs";
}

TEST(CoLLearnerTest, CheckpointResumesBitForBit) {
  const CoLConfig c = SmallConfig();
  auto original = MakeLearner(c);
  UpdateStats stats;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(
        original->Update(MakeBatch(32, kObs, kAct, 32, 10 + i), Phase::kPretrain, &stats).ok());
  }
  LearnerCheckpoint ckpt;
  original->SaveCheckpoint(&ckpt);
  EXPECT_EQ(ckpt.learner_step(), 5u);
  EXPECT_EQ(ckpt.phase(), "pretrain");
  LearnerCheckpoint parsed;
  ASSERT_TRUE(parsed.ParseFromString(ckpt.SerializeAsString()));

  CoLConfig other_seed = c;
  other_seed.seed = 99;
  auto resumed = MakeLearner(other_seed);
  ASSERT_TRUE(resumed->LoadCheckpoint(parsed).ok());
  EXPECT_EQ(resumed->learner_step(), 5u);
  EXPECT_EQ(resumed->pretrain_steps_done(), 5u);

  UpdateStats a, b;
  for (int i = 0; i < 5; ++i) {
    const Batch batch = MakeBatch(32, kObs, kAct, 8, 20 + i);
    ASSERT_TRUE(original->Update(batch, Phase::kTrain, &a).ok());
    ASSERT_TRUE(resumed->Update(batch, Phase::kTrain, &b).ok());
    EXPECT_EQ(a.td_error, b.td_error);
    EXPECT_EQ(a.loss_actor, b.loss_actor);
  }
  LearnerCheckpoint end_a, end_b;
  original->SaveCheckpoint(&end_a);
  resumed->SaveCheckpoint(&end_b);
  EXPECT_EQ(end_a.SerializeAsString(), end_b.SerializeAsString());
}

nn::MlpSpec TestCriticSpec(const CoLConfig& c) {
  return nn::MlpSpec{.input_dim = kObs,
                     .hidden = c.critic_hidden,
                     .output_dim = 1,
                     .hidden_activation = c.hidden_activation,
                     .side_input_dim = kAct,
                     .side_input_layer = c.critic_action_join == CriticActionJoin::kInput ? 0 : 1};
}

// twin_critic (TD3's clipped double Q): the TD target is r + gamma not_done
// min(Q1', Q2'), rebuilt here from the checkpoint's target networks, and the TD
// errors are the first critic's against it.
TEST(CoLLearnerTest, TwinCriticTargetsTheSmallerOfTheTwoTargetCritics) {
  CoLConfig c = SmallConfig();
  c.twin_critic = true;
  c.reward_scale = 0.5f;
  auto learner = MakeLearner(c);
  UpdateStats stats;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(learner->Update(MakeBatch(32, kObs, kAct, 8, 40 + i), Phase::kTrain, &stats).ok());
  }
  LearnerCheckpoint ckpt;
  learner->SaveCheckpoint(&ckpt);
  ASSERT_TRUE(ckpt.has_critic2() && ckpt.has_critic2_target() && ckpt.has_critic2_adam());
  nn::Mlp actor_target(nn::MlpSpec{.input_dim = kObs,
                                   .hidden = c.actor_hidden,
                                   .output_dim = kAct,
                                   .hidden_activation = c.hidden_activation,
                                   .output_activation = nn::Activation::kTanh});
  nn::Mlp critic(TestCriticSpec(c)), target1(TestCriticSpec(c)), target2(TestCriticSpec(c));
  ASSERT_TRUE(nn::FromSnapshot(ckpt.actor_target(), "actor_target", &actor_target).ok());
  ASSERT_TRUE(nn::FromSnapshot(ckpt.critic(), "critic", &critic).ok());
  ASSERT_TRUE(nn::FromSnapshot(ckpt.critic_target(), "critic_target", &target1).ok());
  ASSERT_TRUE(nn::FromSnapshot(ckpt.critic2_target(), "critic2_target", &target2).ok());

  Batch b = SyntheticBatch(32, kObs, kAct, 8, /*terminal_fraction=*/0.3f, 50);
  ASSERT_TRUE(learner->Update(b, Phase::kTrain, &stats).ok());
  ASSERT_EQ(stats.td_error.size(), 32u);
  using Map = Eigen::Map<const nn::Matrix>;
  const nn::Matrix s = Map(b.obs.data(), kObs, 32), s1 = Map(b.next_obs.data(), kObs, 32),
                   a = Map(b.action.data(), kAct, 32);
  nn::MlpTape t0, t1, t2, t3;
  const nn::Matrix a1 = actor_target.Forward(s1, nn::Matrix(), &t0);
  const nn::Matrix q1 = target1.Forward(s1, a1, &t1);
  const nn::Matrix q2 = target2.Forward(s1, a1, &t2);
  const nn::Matrix q = critic.Forward(s, a, &t3);
  int first_smaller = 0, second_smaller = 0;
  for (int i = 0; i < 32; ++i) {
    const auto ui = static_cast<size_t>(i);
    const float not_done = b.terminal[ui] != 0 ? 0.0f : 1.0f;
    const float y = 0.5f * b.reward[ui] + c.gamma * not_done * std::min(q1(0, i), q2(0, i));
    EXPECT_NEAR(stats.td_error[ui], y - q(0, i), 1e-5f) << "row " << i;
    if (not_done > 0) (q1(0, i) < q2(0, i) ? first_smaller : second_smaller) += 1;
  }
  EXPECT_GT(first_smaller, 0);  // the minimum is taken both ways in this batch
  EXPECT_GT(second_smaller, 0);
}

TEST(CoLLearnerTest, TwinCriticCheckpointsResumeBitForBitAndDoNotMixWithOneCritic) {
  CoLConfig c = SmallConfig();
  c.twin_critic = true;
  auto original = MakeLearner(c);
  UpdateStats a, b;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(original->Update(MakeBatch(32, kObs, kAct, 8, 60 + i), Phase::kTrain, &a).ok());
  }
  LearnerCheckpoint ckpt;
  original->SaveCheckpoint(&ckpt);
  auto resumed = MakeLearner(c);
  ASSERT_TRUE(resumed->LoadCheckpoint(ckpt).ok());
  for (int i = 0; i < 3; ++i) {
    const Batch batch = MakeBatch(32, kObs, kAct, 8, 70 + i);
    ASSERT_TRUE(original->Update(batch, Phase::kTrain, &a).ok());
    ASSERT_TRUE(resumed->Update(batch, Phase::kTrain, &b).ok());
    EXPECT_EQ(a.td_error, b.td_error);
  }
  LearnerCheckpoint end_a, end_b;
  original->SaveCheckpoint(&end_a);
  resumed->SaveCheckpoint(&end_b);
  EXPECT_EQ(end_a.SerializeAsString(), end_b.SerializeAsString());

  // One critic's learner refuses a twin checkpoint, and the other way round.
  auto single = MakeLearner(SmallConfig());
  const Status refused = single->LoadCheckpoint(ckpt);
  EXPECT_EQ(refused.code(), StatusCode::kFailedPrecondition) << refused.ToString();
  EXPECT_NE(refused.message().find("twin_critic"), std::string::npos) << refused.ToString();
  LearnerCheckpoint one;
  single->SaveCheckpoint(&one);
  const Status missing = resumed->LoadCheckpoint(one);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("critic2"), std::string::npos) << missing.ToString();
  // Without twin_critic the networks are drawn as before: the same first update.
  auto again = MakeLearner(SmallConfig());
  LearnerCheckpoint fresh_a, fresh_b;
  single->SaveCheckpoint(&fresh_a);
  again->SaveCheckpoint(&fresh_b);
  EXPECT_EQ(fresh_a.SerializeAsString(), fresh_b.SerializeAsString());
  CoLConfig twin = SmallConfig();
  twin.twin_critic = true;
  LearnerCheckpoint twin_fresh;
  MakeLearner(twin)->SaveCheckpoint(&twin_fresh);
  EXPECT_EQ(twin_fresh.actor().SerializeAsString(), fresh_a.actor().SerializeAsString());
  EXPECT_EQ(twin_fresh.critic().SerializeAsString(), fresh_a.critic().SerializeAsString());
}

// q_filter leaves pre-training and the first q_filter_after RL updates alone
// (bit for bit), then filters BC: the same critic and Q term, a smaller BC term.
TEST(CoLLearnerTest, QFilterAppliesToTheRlPhaseAfterItsDelay) {
  CoLConfig c = SmallConfig();
  auto plain = MakeLearner(c);
  c.q_filter = true;
  c.q_filter_after = 2;
  auto filtered = MakeLearner(c);
  UpdateStats a, b;
  const auto same_networks = [&] {
    LearnerCheckpoint ca, cb;
    plain->SaveCheckpoint(&ca);
    filtered->SaveCheckpoint(&cb);
    return ca.SerializeAsString() == cb.SerializeAsString();
  };
  for (int i = 0; i < 3; ++i) {
    const Batch pre = MakeBatch(32, kObs, kAct, 32, 60 + i);
    ASSERT_TRUE(plain->Update(pre, Phase::kPretrain, &a).ok());
    ASSERT_TRUE(filtered->Update(pre, Phase::kPretrain, &b).ok());
    EXPECT_EQ(a.loss_bc, b.loss_bc);
  }
  for (int i = 0; i < 2; ++i) {  // the delay
    const Batch rl = MakeBatch(32, kObs, kAct, 16, 65 + i);
    ASSERT_TRUE(plain->Update(rl, Phase::kTrain, &a).ok());
    ASSERT_TRUE(filtered->Update(rl, Phase::kTrain, &b).ok());
    EXPECT_EQ(a.loss_bc, b.loss_bc) << "RL update " << i;
  }
  EXPECT_TRUE(same_networks());

  const Batch rl = MakeBatch(32, kObs, kAct, 16, 70);
  ASSERT_TRUE(plain->Update(rl, Phase::kTrain, &a).ok());
  ASSERT_TRUE(filtered->Update(rl, Phase::kTrain, &b).ok());
  EXPECT_EQ(a.loss_q, b.loss_q);
  EXPECT_EQ(a.loss_actor, b.loss_actor);
  EXPECT_LT(b.loss_bc, a.loss_bc);
  EXPECT_FALSE(same_networks());

  c.q_filter_after = -1;
  EXPECT_NE(ValidateConfig(c).message().find("q_filter_after"), std::string::npos);
}

// learner_checkpoint_fuzz's first long run (session 9): a checkpoint whose pretraining
// counter was 4.5e280 reached a double-to-uint64 cast (UB). A counter that is not a whole
// number in [0, 2^53] is now refused, naming it, and the learner is unchanged.
TEST(CoLLearnerTest, ACheckpointCounterThatIsNotACountIsRefused) {
  auto learner = MakeLearner(SmallConfig());
  UpdateStats stats;
  ASSERT_TRUE(learner->Update(MakeBatch(32, kObs, kAct, 32, 3), Phase::kPretrain, &stats).ok());
  LearnerCheckpoint good;
  learner->SaveCheckpoint(&good);
  ASSERT_EQ(good.counters().count("pretrain_steps_done"), 1u);
  for (const double bad : {4.53802e+280, -1.0, 2.5, std::nan(""), 1e300 * 1e300}) {
    LearnerCheckpoint ckpt = good;
    (*ckpt.mutable_counters())["pretrain_steps_done"] = bad;
    const Status s = learner->LoadCheckpoint(ckpt);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.ToString().find("counter 'pretrain_steps_done'"), std::string::npos)
        << s.ToString();
    EXPECT_EQ(learner->learner_step(), 1u);
    EXPECT_EQ(learner->pretrain_steps_done(), 1u);
  }
  LearnerCheckpoint large = good;
  (*large.mutable_counters())["pretrain_steps_done"] = 9007199254740992.0;  // 2^53: a count
  ASSERT_TRUE(learner->LoadCheckpoint(large).ok());
  EXPECT_EQ(learner->pretrain_steps_done(), 9007199254740992u);
}

TEST(CoLLearnerTest, CheckpointOfAnotherArchitectureIsRefused) {
  auto small = MakeLearner(SmallConfig());
  LearnerCheckpoint ckpt;
  small->SaveCheckpoint(&ckpt);
  CoLConfig wide = SmallConfig();
  wide.critic_hidden = {32, 32};
  auto other = MakeLearner(wide);
  const std::string before = other->ActorSnapshot().SerializeAsString();
  const Status s = other->LoadCheckpoint(ckpt);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("critic"), std::string::npos) << s.ToString();
  EXPECT_EQ(other->ActorSnapshot().SerializeAsString(), before);  // all or nothing
}

TEST(CoLLearnerTest, BcVariantTouchesOnlyTheActorAndStopsAfterPretraining) {
  auto learner = MakeLearner([] {
    CoLConfig c = *VariantConfig("bc");
    c.actor_hidden = c.critic_hidden = {16, 16};
    return c;
  }());
  UpdateStats stats;
  const Batch b = MakeBatch(16, kObs, kAct, 16, 5);
  ASSERT_TRUE(learner->Update(b, Phase::kPretrain, &stats).ok());
  EXPECT_TRUE(stats.actor_updated);
  EXPECT_FALSE(stats.critic_updated);
  EXPECT_TRUE(stats.td_error.empty());
  const std::string after_pretrain = learner->ActorSnapshot().SerializeAsString();
  ASSERT_TRUE(learner->Update(b, Phase::kTrain, &stats).ok());
  EXPECT_FALSE(stats.actor_updated);
  EXPECT_EQ(learner->learner_step(), 1u);
  EXPECT_EQ(learner->ActorSnapshot().SerializeAsString(), after_pretrain);
}

// A synthetic linear expert a = tanh(M s): pre-training must imitate it.
Batch LinearExpertBatch(int n, uint64_t seed) {
  Batch b = MakeBatch(n, kObs, kAct, n, seed);
  const float m[kAct][kObs] = {{0.8f, -0.5f, 0.2f, 0.0f}, {-0.3f, 0.1f, 0.6f, -0.7f}};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < kAct; ++j) {
      float z = 0;
      for (int k = 0; k < kObs; ++k) z += m[j][k] * b.obs[static_cast<size_t>(i * kObs + k)];
      b.action[static_cast<size_t>(i * kAct + j)] = std::tanh(z);
    }
  }
  return b;
}

class PretrainingTest : public ::testing::TestWithParam<const char*> {};

TEST_P(PretrainingTest, ReducesBcLossOnALinearExpert) {
  CoLConfig c = *VariantConfig(GetParam());
  c.actor_hidden = c.critic_hidden = {32, 32};
  auto learner = MakeLearner(c);
  UpdateStats stats;
  ASSERT_TRUE(learner->Update(LinearExpertBatch(128, 0), Phase::kPretrain, &stats).ok());
  const double initial = stats.loss_bc;
  for (int i = 1; i < 400; ++i) {
    ASSERT_TRUE(
        learner->Update(LinearExpertBatch(128, static_cast<uint64_t>(i)), Phase::kPretrain, &stats)
            .ok());
  }
  EXPECT_LT(stats.loss_bc, initial / 10) << "initial " << initial;
}

INSTANTIATE_TEST_SUITE_P(Variants, PretrainingTest, ::testing::Values("bc", "col"));

}  // namespace
}  // namespace col::learner
