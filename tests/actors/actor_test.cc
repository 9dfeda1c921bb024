// actors::Actor and the in-process VariableClient: the actor acts with the newest
// weights its client offers, swaps them only between steps, keeps the old ones
// when a snapshot does not fit, and observes steps into its adder; EnvironmentLoop
// stamps episodes with the actor's policy version and learner step.
#include "actors/actor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "actors/environment_loop.h"
#include "actors/evaluation_schedule.h"
#include "actors/network_policy.h"
#include "envsim/environment.h"
#include "idl/core/variable_client.h"
#include "learner/col/col_learner.h"

namespace col::actors {
namespace {

// A VariableSource whose weights come from a real CoL actor network.
class Source : public VariableSource {
 public:
  explicit Source(int obs_dim, int action_dim) {
    learner::CoLConfig c;
    c.actor_hidden = {8};
    c.critic_hidden = {8};
    auto l = learner::CoLLearner::Create(c, obs_dim, action_dim);
    EXPECT_TRUE(l.ok());
    learner_ = std::move(l).value();
  }
  uint64_t variables_version() const override { return version; }
  WeightSnapshot Variables() const override {
    WeightSnapshot w = learner_->ActorSnapshot();
    w.set_version(version);
    w.set_learner_step(version * 10);
    w.set_learner_incarnation(incarnation);
    if (broken) w.set_architecture("mlp 3-3 elu tanh");
    if (poison != 0) w.mutable_tensors(0)->set_data(1, poison);
    return w;
  }
  uint64_t version = 1;
  uint64_t incarnation = 0;  // WeightSnapshot.learner_incarnation
  bool broken = false;
  float poison = 0;  // not 0: written into the first tensor (a NaN or an infinity)

 private:
  std::unique_ptr<learner::CoLLearner> learner_;
};

TEST(LocalVariableClientTest, PollReturnsASnapshotOnlyWhenTheVersionMoved) {
  Source source(8, 2);
  LocalVariableClient client(&source);
  auto first = client.Poll();
  ASSERT_TRUE(first.ok() && first->has_value());
  EXPECT_EQ((*first)->version(), 1u);
  auto again = client.Poll();
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->has_value());
  source.version = 2;
  EXPECT_EQ(client.newest_version(), 2u);
  auto second = client.Poll();
  ASSERT_TRUE(second.ok() && second->has_value());
  EXPECT_EQ((*second)->version(), 2u);
}

// Found reading the path weight_snapshot_fuzz covers (docs/fuzzing.md): a well-formed first
// snapshot of a network for 4 observations made the actor of an 8-observation env fail
// PolicyNetwork's REQUIRES (abort) at its next step. It now acts with zeros and says why.
TEST(ActorTest, AFirstSnapshotOfOtherShapesActsWithZerosInsteadOfAborting) {
  Source source(4, 3);
  LocalVariableClient client(&source);
  Actor actor(&client, nullptr);
  auto updated = actor.Update();
  ASSERT_TRUE(updated.ok() && *updated);
  std::vector<float> obs(8, 0.3f), action(2, 7.0f);
  actor.SelectAction(obs, action);
  EXPECT_EQ(action, std::vector<float>(2, 0.0f));
  std::vector<float> fits(4, 0.3f), three(3, 7.0f);
  actor.SelectAction(fits, three);
  EXPECT_NE(three, std::vector<float>(3, 0.0f)) << "the network still acts where it fits";
}

TEST(ActorTest, UpdatesBetweenStepsAndKeepsOldWeightsWhenASnapshotDoesNotFit) {
  Source source(8, 2);
  LocalVariableClient client(&source);
  Actor actor(&client, nullptr);
  std::vector<float> obs(8, 0.3f), action(2, 7.0f);
  actor.SelectAction(obs, action);
  EXPECT_EQ(action, std::vector<float>(2, 0.0f)) << "no weights yet: zeros";
  EXPECT_FALSE(actor.has_weights());

  auto updated = actor.Update();
  ASSERT_TRUE(updated.ok() && *updated);
  EXPECT_EQ(actor.policy_version(), 1u);
  EXPECT_EQ(actor.learner_step(), 10u);
  actor.SelectAction(obs, action);
  const std::vector<float> acted = action;
  EXPECT_NE(acted, std::vector<float>(2, 0.0f));

  auto nothing_new = actor.Update();
  ASSERT_TRUE(nothing_new.ok());
  EXPECT_FALSE(*nothing_new);

  source.version = 2;
  source.broken = true;
  auto refused = actor.Update();
  ASSERT_TRUE(refused.ok());
  EXPECT_FALSE(*refused);
  EXPECT_EQ(actor.weights_refused(), 1u);
  EXPECT_EQ(actor.policy_version(), 1u);
  actor.SelectAction(obs, action);
  EXPECT_EQ(action, acted) << "the old weights stay in use";
}

// A learner restarted from its checkpoint publishes versions older than the ones
// the actor acts with: taken, because they come from another learner incarnation;
// an older version of the same incarnation is not.
TEST(ActorTest, OlderVersionsAreTakenOnlyFromARestartedLearner) {
  Source source(8, 2);
  LocalVariableClient client(&source);
  Actor actor(&client, nullptr);
  source.version = 40;
  source.incarnation = 7;
  ASSERT_TRUE(actor.Update().value());
  source.version = 39;
  EXPECT_FALSE(actor.Update().value()) << "older, same learner";
  EXPECT_EQ(actor.policy_version(), 40u);
  source.version = 30;
  source.incarnation = 8;  // restarted from a checkpoint at version 30
  ASSERT_TRUE(actor.Update().value());
  EXPECT_EQ(actor.policy_version(), 30u);
  EXPECT_EQ(actor.learner_step(), 300u);
}

TEST(ActorTest, NonFiniteWeightsAreRefusedBeforeUseAndNewerGoodOnesStillLoad) {
  Source source(8, 2);
  LocalVariableClient client(&source);
  Actor actor(&client, nullptr);
  std::vector<float> obs(8, 0.3f), action(2, 0.0f);
  // No weights yet: a NaN snapshot must not become the first network either.
  source.poison = std::numeric_limits<float>::quiet_NaN();
  auto first = actor.Update();
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(*first);
  EXPECT_FALSE(actor.has_weights());
  EXPECT_EQ(actor.weights_refused(), 1u);

  source.version = 2;
  source.poison = 0;
  ASSERT_TRUE(actor.Update().ok());
  EXPECT_EQ(actor.policy_version(), 2u);
  actor.SelectAction(obs, action);
  const std::vector<float> acted = action;

  source.version = 3;
  source.poison = std::numeric_limits<float>::infinity();
  auto refused = actor.Update();
  ASSERT_TRUE(refused.ok());
  EXPECT_FALSE(*refused);
  EXPECT_EQ(actor.weights_refused(), 2u);
  EXPECT_EQ(actor.policy_version(), 2u);
  actor.SelectAction(obs, action);
  EXPECT_EQ(action, acted);
  for (float a : action) EXPECT_TRUE(std::isfinite(a));

  source.version = 4;
  source.poison = 0;
  auto newer = actor.Update();
  ASSERT_TRUE(newer.ok());
  EXPECT_TRUE(*newer) << "a refused snapshot does not lock out the next";
  EXPECT_EQ(actor.policy_version(), 4u);
}

TEST(ActorTest, TheLoopStampsEpisodesAndTheAdderReceivesEverySteps) {
  auto env = envsim::MakeEnvironment("lunar-lander-continuous");
  ASSERT_TRUE(env.ok());
  const EnvironmentSpec spec = (*env)->spec();
  Source source(spec.obs_dim, spec.action_dim);
  source.version = 4;
  LocalVariableClient client(&source);
  uint64_t steps_sent = 0;
  ChunkAdder adder(0, spec, 1, AdderConfig{.chunk_steps = 16}, [&](TransitionChunk&& chunk) {
    steps_sent += static_cast<uint64_t>(chunk.num_steps());
    EXPECT_EQ(chunk.policy_version(), 4u);
    return Status::Ok();
  });
  Actor actor(&client, &adder);
  ASSERT_TRUE(actor.Update().ok());
  std::vector<EpisodeSummary> episodes;
  std::vector<std::unique_ptr<envsim::Environment>> envs;
  envs.push_back(std::move(env).value());
  EnvironmentLoop loop(std::move(envs), &actor, LoopConfig{.actor_id = 0, .seed = 1},
                       [&](const EpisodeSummary& e) { episodes.push_back(e); });
  EXPECT_TRUE(loop.between_episodes());
  ASSERT_TRUE(loop.StepAll().ok());
  EXPECT_FALSE(loop.between_episodes());  // an on-policy actor keeps its weights now
  while (episodes.empty()) ASSERT_TRUE(loop.StepAll().ok());
  EXPECT_TRUE(loop.between_episodes());  // the one episode ended; the next not begun
  ASSERT_TRUE(loop.AbortEpisodes().ok());
  EXPECT_EQ(steps_sent, loop.env_steps());
  EXPECT_EQ(episodes[0].policy_version(), 4u);
  EXPECT_EQ(episodes[0].learner_step(), 40u);
  const auto evals = loop.Evaluate(std::vector<uint64_t>{7});
  ASSERT_EQ(evals.size(), 1u);
  EXPECT_TRUE(evals[0].evaluation());
  EXPECT_EQ(steps_sent, loop.env_steps()) << "evaluation steps are not observed";
}

// With a discount, every episode carries sum_t discount^t r_t and an evaluation
// episode its first state (what a critic's Q(s0, pi(s0)) is set against); the
// same episode stepped by hand gives the same numbers. Without one, neither.
TEST(ActorTest, EpisodesCarryTheirDiscountedReturnAndEvaluationsTheirFirstState) {
  auto make_env = [] { return envsim::MakeEnvironment("lunar-lander-continuous").value(); };
  const EnvironmentSpec spec = make_env()->spec();
  Source source(spec.obs_dim, spec.action_dim);
  source.version = 2;
  LocalVariableClient client(&source);
  ChunkAdder adder(0, spec, 1, AdderConfig{}, [](TransitionChunk&&) { return Status::Ok(); });
  Actor actor(&client, &adder);
  ASSERT_TRUE(actor.Update().ok());
  std::vector<EpisodeSummary> episodes;
  std::vector<std::unique_ptr<envsim::Environment>> envs;
  envs.push_back(make_env());
  EnvironmentLoop loop(std::move(envs), &actor,
                       LoopConfig{.actor_id = 0, .seed = 1, .discount = 0.9},
                       [&](const EpisodeSummary& e) { episodes.push_back(e); });
  while (episodes.empty()) ASSERT_TRUE(loop.StepAll().ok());
  EXPECT_TRUE(episodes[0].has_discounted_return());
  EXPECT_EQ(episodes[0].initial_obs_size(), 0) << "training episodes do not carry s0";
  const auto evals = loop.Evaluate(std::vector<uint64_t>{7});
  ASSERT_EQ(evals.size(), 1u);

  auto env = make_env();
  std::vector<float> obs(static_cast<size_t>(spec.obs_dim)), next(obs.size()),
      action(static_cast<size_t>(spec.action_dim));
  env->Reset(7, obs);
  const std::vector<float> s0 = obs;
  double discounted = 0, power = 1, undiscounted = 0;
  for (;;) {
    actor.SelectAction(obs, action);
    const envsim::StepResult r = env->Step(action, next);
    undiscounted += r.reward;
    discounted += power * r.reward;
    power *= 0.9;
    std::swap(obs, next);
    if (r.terminated || r.truncated) break;
  }
  EXPECT_EQ(evals[0].episode_return(), undiscounted);
  ASSERT_TRUE(evals[0].has_discounted_return());
  EXPECT_NEAR(evals[0].discounted_return(), discounted,
              1e-9 * std::fabs(discounted));  // FMA may differ
  EXPECT_NE(discounted, undiscounted);
  EXPECT_EQ(std::vector<float>(evals[0].initial_obs().begin(), evals[0].initial_obs().end()), s0);

  std::vector<std::unique_ptr<envsim::Environment>> plain_envs;
  plain_envs.push_back(make_env());
  EnvironmentLoop plain(std::move(plain_envs), &actor, LoopConfig{.actor_id = 0, .seed = 1},
                        nullptr);
  EXPECT_FALSE(plain.Evaluate(std::vector<uint64_t>{7})[0].has_discounted_return());
}

TEST(EvaluationScheduleTest, FirstAtOnceThenEveryNUpdatesOrAfterSecondsWithNewWeights) {
  using Clock = EvaluationSchedule::Clock;
  const Clock::time_point t0 = Clock::now();
  EvaluationSchedule by_updates(1000, 0, t0);
  EXPECT_TRUE(by_updates.Due(0, t0)) << "the first evaluation as soon as there are weights";
  by_updates.Started(20000, t0);
  EXPECT_FALSE(by_updates.Due(20000, t0 + std::chrono::hours(1)));
  EXPECT_FALSE(by_updates.Due(20999, t0));
  EXPECT_TRUE(by_updates.Due(21000, t0));

  EvaluationSchedule by_time(0, 5.0, t0);
  by_time.Started(10, t0);
  EXPECT_FALSE(by_time.Due(11, t0 + std::chrono::seconds(4)));
  EXPECT_TRUE(by_time.Due(11, t0 + std::chrono::seconds(5)));
  EXPECT_FALSE(by_time.Due(10, t0 + std::chrono::seconds(50))) << "same weights: nothing new";
  EXPECT_FALSE(by_time.Due(1000000, t0 + std::chrono::seconds(1))) << "updates not counted";
}

}  // namespace
}  // namespace col::actors
