// DapgLearner: with no demonstrations (or lambda0 = 0) an iteration is plain
// NPG; demonstrations change it; an iteration's KL is the promised delta / 2;
// bad batches are refused without a change; checkpoints resume bit-for-bit;
// BC pre-training brings the mean close to the heuristic expert on its states.
#include "learner/dapg/dapg_learner.h"

#include <gtest/gtest.h>

#include <random>

#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/expert.h"
#include "learner/nn/policy.h"

namespace col::learner {
namespace {

constexpr int kObs = 3;
constexpr int kAct = 2;

DapgConfig SmallConfig() {
  DapgConfig c;
  c.policy_hidden = {8, 8};
  c.baseline_hidden = {16};
  c.baseline_batch_size = 16;
  c.seed = 42;
  return c;
}

// Three complete episodes (terminal, time limit, terminal) whose reward favours
// positive first action components, so the gradient is not zero.
Batch Trajectories(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal;
  const std::vector<std::pair<int, bool>> episodes{{20, true}, {30, false}, {25, true}};
  int n = 0;
  for (auto [len, terminal] : episodes) n += len;
  Batch b;
  b.Resize(n, kObs, kAct);
  int row = 0;
  for (auto [len, terminal] : episodes) {
    for (int t = 0; t < len; ++t, ++row) {
      const auto r = static_cast<size_t>(row);
      for (int k = 0; k < kObs; ++k) b.obs[r * kObs + k] = normal(rng);
      for (int k = 0; k < kAct; ++k) b.action[r * kAct + k] = normal(rng);
      b.next_obs = b.obs;
      b.reward[r] = b.action[r * kAct] - 0.1f * b.obs[r * kObs];
      b.terminal[r] = terminal && t == len - 1 ? 1 : 0;
      b.truncated[r] = !terminal && t == len - 1 ? 1 : 0;
      b.buffer[r] = BUFFER_AGENT;
    }
  }
  return b;
}

Batch Demos(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal;
  Batch b;
  b.Resize(n, kObs, kAct);
  for (float& v : b.obs) v = normal(rng);
  for (size_t i = 0; i < static_cast<size_t>(n); ++i) {
    b.action[i * kAct] = 0.8f;
    b.action[i * kAct + 1] = -0.5f * b.obs[i * kObs + 1];
  }
  std::fill(b.buffer.begin(), b.buffer.end(), BUFFER_EXPERT);
  return b;
}

std::unique_ptr<DapgLearner> Make(const DapgConfig& c, const Batch& demos) {
  auto r = DapgLearner::Create(c, kObs, kAct, demos);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return std::move(r).value();
}

TEST(DapgLearnerTest, WithoutDemonstrationsItIsPlainNpg) {
  const Batch batch = Trajectories(1);
  DapgConfig zero = SmallConfig();
  zero.lambda0 = 0.0;
  auto plain = Make(SmallConfig(), Batch());
  auto demos_unweighted = Make(zero, Demos(40, 2));
  DapgConfig weighted = SmallConfig();
  weighted.lambda0 = 1.0;
  auto demos_weighted = Make(weighted, Demos(40, 2));
  ASSERT_EQ(plain->FlatPolicy(), demos_weighted->FlatPolicy());  // same initialisation
  EXPECT_EQ(plain->pretrain_steps_total(), 0u);                  // no demos: no BC either

  UpdateStats s;
  for (auto* l : {plain.get(), demos_unweighted.get(), demos_weighted.get()}) {
    ASSERT_TRUE(l->Update(batch, Phase::kTrain, &s).ok());
  }
  // The pseudo-advantage terms vanish: the same update, bit for bit.
  EXPECT_EQ(plain->FlatPolicy(), demos_unweighted->FlatPolicy());
  // ... and they do not when they weigh in.
  EXPECT_NE(plain->FlatPolicy(), demos_weighted->FlatPolicy());
  EXPECT_EQ(plain->iterations(), 1u);
  EXPECT_EQ(plain->learner_step(), 1u);
}

TEST(DapgLearnerTest, AnIterationStepsByTheTrustRegion) {
  DapgConfig c = SmallConfig();
  c.delta = 0.02;
  auto l = Make(c, Demos(40, 2));
  const std::vector<double> before = l->FlatPolicy();
  UpdateStats s;
  ASSERT_TRUE(l->Update(Trajectories(3), Phase::kTrain, &s).ok());
  EXPECT_NEAR(s.loss_actor, c.delta / 2, 0.3 * c.delta / 2);  // the step's mean KL
  EXPECT_GT(s.loss_q, 0.0);  // the baseline's error before its first fit
  EXPECT_TRUE(s.actor_updated && s.critic_updated);
  EXPECT_NE(l->FlatPolicy(), before);
  // The acting snapshot carries the log std.
  const WeightSnapshot w = l->ActorSnapshot();
  EXPECT_EQ(w.action_log_std_size(), kAct);
  EXPECT_EQ(w.architecture(), "mlp 3-8-8-2 tanh identity");
}

TEST(DapgLearnerTest, BadBatchesAreRefusedWithoutChange) {
  auto l = Make(SmallConfig(), Demos(40, 2));
  const std::vector<double> before = l->FlatPolicy();
  UpdateStats s;
  Batch open = Trajectories(1);
  open.terminal.back() = 0;
  Status st = l->Update(open, Phase::kTrain, &s);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("complete trajectories"), std::string::npos) << st.ToString();
  Batch mixed = Trajectories(1);
  mixed.buffer[0] = BUFFER_EXPERT;
  st = l->Update(mixed, Phase::kTrain, &s);
  EXPECT_NE(st.message().find("expert rows"), std::string::npos) << st.ToString();
  Batch wrong = Trajectories(1);
  wrong.action.pop_back();
  st = l->Update(wrong, Phase::kTrain, &s);
  EXPECT_NE(st.message().find("action"), std::string::npos) << st.ToString();
  EXPECT_EQ(l->FlatPolicy(), before);
  EXPECT_EQ(l->learner_step(), 0u);
  EXPECT_FALSE(DapgLearner::Create(SmallConfig(), kObs + 1, kAct, Demos(4, 1)).ok());
}

TEST(DapgLearnerTest, CheckpointResumesBitForBit) {
  const Batch demos = Demos(40, 2);
  auto a = Make(SmallConfig(), demos);
  UpdateStats s;
  ASSERT_TRUE(a->Update(demos, Phase::kPretrain, &s).ok());
  ASSERT_TRUE(a->Update(Trajectories(1), Phase::kTrain, &s).ok());
  LearnerCheckpoint ck;
  a->SaveCheckpoint(&ck);
  DapgConfig other_seed = SmallConfig();
  other_seed.seed = 7;
  auto b = Make(other_seed, demos);
  ASSERT_TRUE(b->LoadCheckpoint(ck).ok());
  EXPECT_EQ(b->iterations(), 1u);
  EXPECT_EQ(b->pretrain_steps_done(), 1u);
  ASSERT_TRUE(a->Update(Trajectories(5), Phase::kTrain, &s).ok());
  ASSERT_TRUE(b->Update(Trajectories(5), Phase::kTrain, &s).ok());
  EXPECT_EQ(a->FlatPolicy(), b->FlatPolicy());
  LearnerCheckpoint ca, cb;
  a->SaveCheckpoint(&ca);
  b->SaveCheckpoint(&cb);
  EXPECT_EQ(ca.critic().SerializeAsString(), cb.critic().SerializeAsString());

  // A counter that is not a count (learner_checkpoint_fuzz: 4.5e280 reached a UB cast).
  const uint64_t iterations_before = b->iterations();
  for (const char* name : {"pretrain_steps_done", "dapg_iterations"}) {
    LearnerCheckpoint bad = ck;
    ASSERT_EQ(bad.counters().count(name), 1u) << name;
    (*bad.mutable_counters())[name] = 4.53802e+280;
    const Status st = b->LoadCheckpoint(bad);
    ASSERT_FALSE(st.ok()) << name;
    EXPECT_NE(st.ToString().find(std::string("counter '") + name + "'"), std::string::npos)
        << st.ToString();
    EXPECT_EQ(b->iterations(), iterations_before);
  }

  LearnerCheckpoint no_std = ck;
  no_std.mutable_actor()->clear_action_log_std();
  const std::vector<double> kept = b->FlatPolicy();
  EXPECT_FALSE(b->LoadCheckpoint(no_std).ok());
  EXPECT_EQ(b->FlatPolicy(), kept);
}

// BC pre-training as the Learner runs it (uniform minibatches with replacement
// of bc_batch_size, bc_epochs x demo transitions / bc_batch_size steps, the
// authors' defaults) brings the policy mean close to the heuristic expert on
// the demonstration states of LunarLanderContinuous.
TEST(DapgLearnerTest, BcPretrainingBringsTheMeanCloseToTheExpert) {
  auto env = envsim::MakeEnvironment("lunar-lander-continuous");
  auto expert = envsim::MakeExpert("lunar-lander-continuous", "heuristic");
  ASSERT_TRUE(env.ok() && expert.ok());
  const int obs_dim = (*env)->spec().obs_dim, act_dim = (*env)->spec().action_dim;
  std::vector<float> obs, act;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    auto ep = envsim::RecordEpisode(**env, **expert, seed);
    ASSERT_TRUE(ep.ok());
    obs.insert(obs.end(), ep->obs().begin(), ep->obs().end());
    act.insert(act.end(), ep->action().begin(), ep->action().end());
  }
  const int m = static_cast<int>(act.size()) / act_dim;
  Batch demos;
  demos.Resize(m, obs_dim, act_dim);
  demos.obs = obs;
  demos.action = act;
  DapgConfig c;
  c.seed = 1;
  auto r = DapgLearner::Create(c, obs_dim, act_dim, demos);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  DapgLearner& l = **r;

  const auto mse = [&]() {
    auto net = nn::PolicyNetwork::FromSnapshot(l.ActorSnapshot());
    EXPECT_TRUE(net.ok());
    std::vector<float> a(static_cast<size_t>(act_dim));
    double sum = 0;
    for (int i = 0; i < m; ++i) {
      (*net)->Act(std::span<const float>(obs).subspan(static_cast<size_t>(i * obs_dim),
                                                      static_cast<size_t>(obs_dim)),
                  a);
      for (int k = 0; k < act_dim; ++k) {
        const double d = a[static_cast<size_t>(k)] - act[static_cast<size_t>(i * act_dim + k)];
        sum += d * d;
      }
    }
    return sum / static_cast<double>(m * act_dim);
  };
  const double before = mse();
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> pick(0, m - 1);
  Batch mb;
  mb.Resize(c.bc_batch_size, obs_dim, act_dim);
  std::fill(mb.buffer.begin(), mb.buffer.end(), BUFFER_EXPERT);
  UpdateStats s;
  ASSERT_GT(l.pretrain_steps_total(), 0u);
  while (l.pretrain_steps_done() < l.pretrain_steps_total()) {
    for (int j = 0; j < c.bc_batch_size; ++j) {
      const int i = pick(rng);
      std::copy_n(obs.begin() + i * obs_dim, obs_dim, mb.obs.begin() + j * obs_dim);
      std::copy_n(act.begin() + i * act_dim, act_dim, mb.action.begin() + j * act_dim);
    }
    ASSERT_TRUE(l.Update(mb, Phase::kPretrain, &s).ok());
  }
  const double after = mse();
  std::printf("BC on %d heuristic transitions, %llu steps: mean-vs-expert MSE %.4f -> %.4f\n", m,
              static_cast<unsigned long long>(l.pretrain_steps_done()), before, after);
  EXPECT_LT(after, 0.5 * before);
  EXPECT_LT(after, 0.15);
}

}  // namespace
}  // namespace col::learner
