// learner::Learner, the one learner role of col-train and col-learner, tested in
// one process against a fake ReplayClient (the seam): one batch per Step, PER
// priorities sent once without epsilon, the pre-training budget exactly,
// metrics rows with interval means and evaluation rows, the final row.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "learner/learner.h"
#include "learner/nn/finite.h"
#include "learner/train/metrics.h"
#include "tests/learner/test_util.h"

namespace col::learner {
namespace {

constexpr int kObs = 4;
constexpr int kAct = 2;

// Serves synthetic batches (n_expert = all for expert-only requests) and records
// what the learner sends back.
class FakeReplay : public ReplayClient {
 public:
  Status Insert(const TransitionChunk&) override { return Status::Ok(); }
  Result<bool> Sample(const SampleSpec& spec, Batch* out) override {
    ++samples;
    if (spec.expert_only) ++expert_only_samples;
    if (empty) return false;
    *out = testing::MakeBatch(spec.batch_size, kObs, kAct,
                              spec.expert_only ? spec.batch_size : spec.batch_size / 4, samples);
    for (int i = 0; i < out->size; ++i) out->item_id[static_cast<size_t>(i)] = 1000 + i;
    if (reward) std::fill(out->reward.begin(), out->reward.end(), *reward);
    return true;
  }
  Status UpdatePriorities(std::span<const uint64_t> ids, std::span<const float> abs_td) override {
    priority_ids.assign(ids.begin(), ids.end());
    priorities.assign(abs_td.begin(), abs_td.end());
    return Status::Ok();
  }
  uint64_t inserts_total() const override { return 0; }

  bool empty = false;
  std::optional<float> reward;  // when set, every row's reward
  uint64_t samples = 0, expert_only_samples = 0;
  std::vector<uint64_t> priority_ids;
  std::vector<float> priorities;
};

class LearnerRoleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("col-learner-role." + std::to_string(::getpid()) + "." +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    config_.out = dir_.string();
    config_.seed = 3;
    config_.log_every = 3;
    config_.eval_episodes = 2;
    config_.learner.actor_hidden = {16, 16};
    config_.learner.critic_hidden = {16, 16};
    config_.learner.batch_size = 16;
    config_.learner.pretrain_steps = 7;
    spec_.name = "test";
    spec_.obs_dim = kObs;
    spec_.action_dim = kAct;
    spec_.action_low = {-1, -1};
    spec_.action_high = {1, 1};
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }

  std::unique_ptr<Learner> Make(LearnerOptions o = {}) {
    o.env_steps = [this] { return env_steps_; };
    auto r = Learner::Create(config_, spec_, &replay_, o);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    auto learner = std::move(r).value();
    EXPECT_TRUE(learner->OpenRunFiles(false).ok());
    return learner;
  }

  // metrics.csv rows (header dropped), each split at commas.
  std::vector<std::vector<std::string>> Rows() const {
    std::ifstream in(dir_ / "metrics.csv");
    std::string line;
    std::vector<std::vector<std::string>> rows;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> cells;
      std::stringstream s(line);
      std::string cell;
      while (std::getline(s, cell, ',')) cells.push_back(cell);
      if (line.back() == ',') cells.push_back("");
      rows.push_back(cells);
    }
    return rows;
  }

  std::filesystem::path dir_;
  TrainConfig config_;
  EnvironmentSpec spec_;
  FakeReplay replay_;
  uint64_t env_steps_ = 0;
};

// Column indices of RunWriter::kMetricsHeader.
constexpr size_t kEnvSteps = 0, kUpdates = 1, kPhase = 2, kEvalMean = 5, kLossQ = 7,
                 kUpdatesPerS = 11, kEvalDiscounted = 15, kEvalInitialValue = 16;

TEST_F(LearnerRoleTest, PretrainTakesExactlyTheBudgetOnExpertBatches) {
  auto learner = Make();
  int between = 0;
  ASSERT_TRUE(learner
                  ->Pretrain(nullptr,
                             [&] {
                               ++between;
                               return Status::Ok();
                             })
                  .ok());
  EXPECT_EQ(learner->learner_step(), 7u);
  EXPECT_EQ(learner->algorithm().pretrain_steps_done(), 7u);
  EXPECT_EQ(replay_.samples, 7u);
  EXPECT_EQ(replay_.expert_only_samples, 7u);
  EXPECT_EQ(between, 7);
  const auto rows = Rows();
  ASSERT_EQ(rows.size(), 2u);  // at 3 and 6 updates
  EXPECT_EQ(rows[0][kUpdates], "3");
  EXPECT_EQ(rows[1][kUpdates], "6");
  EXPECT_EQ(rows[1][kPhase], "pretrain");
}

TEST_F(LearnerRoleTest, StoppingEndsPretrainingEarlyAndWithoutError) {
  auto learner = Make();
  ASSERT_TRUE(learner->Pretrain([&] { return learner->learner_step() >= 2; }, nullptr).ok());
  EXPECT_EQ(learner->learner_step(), 2u);
}

TEST_F(LearnerRoleTest, PrioritizedVariantSendsAbsoluteTdErrorsWithoutEpsilon) {
  config_.learner.prioritized_replay = true;
  config_.per_epsilon = 0.5f;  // large: an added epsilon could not hide in rounding
  auto learner = Make();
  UpdateStats stats;
  ASSERT_TRUE(learner->Step(Phase::kTrain, &stats).ok());
  ASSERT_EQ(stats.td_error.size(), 16u);
  ASSERT_EQ(replay_.priorities.size(), 16u);
  for (size_t i = 0; i < stats.td_error.size(); ++i) {
    EXPECT_EQ(replay_.priorities[i], std::fabs(stats.td_error[i])) << i;
  }
  EXPECT_EQ(replay_.priority_ids.front(), 1000u);
}

TEST_F(LearnerRoleTest, NoPrioritiesForUniformVariants) {
  auto learner = Make();
  ASSERT_TRUE(learner->Step(Phase::kTrain).ok());
  EXPECT_TRUE(replay_.priorities.empty());
}

TEST_F(LearnerRoleTest, RowsHoldIntervalMeansOfTheLossesAndRates) {
  auto learner = Make();
  learner->StartRl();
  double sum_q = 0;
  for (int i = 0; i < 4; ++i) {
    UpdateStats s;
    ASSERT_TRUE(learner->Step(Phase::kTrain, &s).ok());
    sum_q += s.loss_q;
  }
  env_steps_ = 100;
  ASSERT_TRUE(learner->WriteRow().ok());
  UpdateStats last;
  ASSERT_TRUE(learner->Step(Phase::kTrain, &last).ok());
  env_steps_ = 150;
  ASSERT_TRUE(learner->WriteRow().ok());
  const auto rows = Rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][kEnvSteps], "100");
  EXPECT_EQ(rows[0][kPhase], "train");
  EXPECT_NEAR(std::stod(rows[0][kLossQ]), sum_q / 4, 1e-5 * std::fabs(sum_q / 4) + 1e-9);
  EXPECT_GT(std::stod(rows[0][kUpdatesPerS]), 0.0);
  EXPECT_GT(std::stod(rows[0][kUpdatesPerS + 1]), 0.0);
  // The second interval holds only the fifth update.
  EXPECT_NEAR(std::stod(rows[1][kLossQ]), last.loss_q, 1e-5 * std::fabs(last.loss_q) + 1e-9);
}

TEST_F(LearnerRoleTest, EvaluationRowWhenEveryEpisodeOfAStepIsIn) {
  auto learner = Make();
  EpisodeSummary e;
  e.set_evaluation(true);
  e.set_learner_step(0);
  e.set_episode_return(10);
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  EXPECT_TRUE(Rows().empty());
  e.set_episode_return(20);
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  const auto rows = Rows();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(std::stod(rows[0][kEvalMean]), 15.0);
  ASSERT_TRUE(learner->last_eval().has_value());
  EXPECT_EQ(*learner->last_eval(), 15.0);
}

// An evaluation of the weights the learner has now: each episode's first state
// gets the algorithm's estimate of its discounted return, and the row carries the
// means of both, so the critic's overestimation can be read off metrics.csv.
TEST_F(LearnerRoleTest, EvaluationRowsCarryTheDiscountedReturnAndTheCriticsEstimate) {
  auto learner = Make();
  const std::vector<float> s0a(kObs, 0.25f), s0b(kObs, -0.5f);
  const double va = *learner->algorithm().InitialValue(s0a);
  const double vb = *learner->algorithm().InitialValue(s0b);
  EXPECT_NE(va, vb);
  EpisodeSummary e;
  e.set_evaluation(true);
  e.set_learner_step(learner->learner_step());
  e.set_episode_return(10);
  e.set_discounted_return(6);
  e.mutable_initial_obs()->Assign(s0a.begin(), s0a.end());
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  e.set_discounted_return(8);
  e.mutable_initial_obs()->Assign(s0b.begin(), s0b.end());
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  const auto rows = Rows();
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_EQ(rows[0].size(), kEvalInitialValue + 1);
  EXPECT_EQ(std::stod(rows[0][kEvalDiscounted]), 7.0);
  EXPECT_NEAR(std::stod(rows[0][kEvalInitialValue]), (va + vb) / 2, 1e-4);
  // episodes.csv: each episode's own pair, the estimate in the last column.
  std::ifstream in(dir_ / "episodes.csv");
  std::string header, first, second;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(header.substr(header.size() - 32), ",discounted_return,initial_value") << header;
  EXPECT_NEAR(std::stod(first.substr(first.rfind(',') + 1)), va, 1e-4) << first;
  EXPECT_NE(first.find(",6.0000,"), std::string::npos) << first;
  EXPECT_NEAR(std::stod(second.substr(second.rfind(',') + 1)), vb, 1e-4) << second;

  // Episodes of older weights (a remote evaluator's, late) get no estimate: the
  // critic has moved on. Their discounted return still counts.
  learner->StartRl();
  ASSERT_TRUE(learner->Step(Phase::kTrain).ok());
  e.set_learner_step(0);
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  const auto later = Rows();
  ASSERT_EQ(later.size(), 2u);
  EXPECT_EQ(std::stod(later[1][kEvalDiscounted]), 8.0);
  EXPECT_EQ(later[1][kEvalInitialValue], "");
}

// col-learner's evaluator reports at any moment: the evaluation waits for the
// next log row (or the final one) so every row closes a log interval.
TEST_F(LearnerRoleTest, WithEvalWithNextRowAnEvaluationFillsTheNextRow) {
  LearnerOptions o;
  o.eval_with_next_row = true;
  auto learner = Make(o);
  EpisodeSummary e;
  e.set_evaluation(true);
  e.set_episode_return(4);
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  EXPECT_TRUE(Rows().empty());
  env_steps_ = 50;
  ASSERT_TRUE(learner->WriteRow().ok());
  ASSERT_TRUE(learner->WriteRow().ok());
  auto rows = Rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(std::stod(rows[0][kEvalMean]), 4.0);
  EXPECT_EQ(rows[1][kEvalMean], "") << "the evaluation fills one row only";
  // One still waiting at the end makes the final row even when nothing moved.
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  ASSERT_TRUE(learner->ObserveEpisode(e).ok());
  ASSERT_TRUE(learner->Finish().ok());
  rows = Rows();
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(std::stod(rows[2][kEvalMean]), 4.0);
}

TEST_F(LearnerRoleTest, FinishWritesTheFinalRowOnlyWhenTheRunMoved) {
  auto learner = Make();
  learner->StartRl();
  ASSERT_TRUE(learner->Step(Phase::kTrain).ok());
  env_steps_ = 10;
  ASSERT_TRUE(learner->WriteRow().ok());
  ASSERT_TRUE(learner->Finish().ok());
  EXPECT_EQ(Rows().size(), 1u);
  env_steps_ = 20;
  ASSERT_TRUE(learner->Finish().ok());
  const auto rows = Rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][kEnvSteps], "20");
}

TEST_F(LearnerRoleTest, AStepWithoutABatchIsOkFalseOrAnErrorWhenRequired) {
  replay_.empty = true;
  auto learner = Make();
  auto r = learner->Step(Phase::kTrain);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(*r);
  EXPECT_EQ(learner->learner_step(), 0u);
  LearnerOptions required;
  required.batch_required = true;
  auto strict = Make(required);
  EXPECT_EQ(strict->Step(Phase::kTrain).status().code(), StatusCode::kUnavailable);
}

TEST_F(LearnerRoleTest, PublishesEveryNRlUpdatesAndNotInPretraining) {
  std::vector<WeightSnapshot> published;
  LearnerOptions o;
  o.publish = [&](const WeightSnapshot& w) {
    published.push_back(w);
    return Status::Ok();
  };
  o.publish_every = 2;
  auto learner = Make(o);
  ASSERT_TRUE(learner->Pretrain(nullptr, nullptr).ok());
  EXPECT_TRUE(published.empty());
  learner->StartRl();
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(learner->Step(Phase::kTrain).ok());
  ASSERT_EQ(published.size(), 2u);
  EXPECT_EQ(published[0].version(), 1u);
  EXPECT_EQ(published[1].version(), 2u);
  EXPECT_EQ(published[1].learner_step(), 11u);
  EXPECT_EQ(published[1].phase(), "train");
  // The in-process view is versioned by the learner step.
  EXPECT_EQ(learner->variables_version(), 12u);
  EXPECT_EQ(learner->Variables().version(), 12u);
}

TEST_F(LearnerRoleTest, ADueSnapshotWaitsUntilPublishReadySaysSoAndGoesAtTheNextUpdate) {
  std::vector<WeightSnapshot> published;
  bool ready = false;
  int asked = 0;
  LearnerOptions o;
  o.publish = [&](const WeightSnapshot& w) {
    published.push_back(w);
    return Status::Ok();
  };
  o.publish_every = 2;
  o.publish_ready = [&] {
    ++asked;
    return ready;
  };
  auto learner = Make(o);
  ASSERT_TRUE(learner->Pretrain(nullptr, nullptr).ok());
  learner->StartRl();
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(learner->Step(Phase::kTrain).ok());
  EXPECT_TRUE(published.empty()) << "held while not ready";
  EXPECT_EQ(asked, 4) << "asked at each update from the first due one on";
  ready = true;
  ASSERT_TRUE(learner->Step(Phase::kTrain).ok());
  ASSERT_EQ(published.size(), 1u);
  EXPECT_EQ(published[0].version(), 1u) << "a held snapshot takes no version";
  EXPECT_EQ(published[0].learner_step(), learner->learner_step());
  // The count restarts from the snapshot that went.
  ASSERT_TRUE(learner->Step(Phase::kTrain).ok());
  EXPECT_EQ(published.size(), 1u);
  ASSERT_TRUE(learner->Step(Phase::kTrain).ok());
  EXPECT_EQ(published.size(), 2u);
}

}  // namespace
}  // namespace col::learner

namespace col::learner {
namespace {

// Issue 14: a finite but absurd reward (3e38) drove the losses and then the
// weights to NaN, the actors acted NaN and the final checkpoint saved the NaN
// network. Now the first non-finite loss stops the learner: no more updates,
// no snapshot, no checkpoint, and the checkpoint file keeps the good network.
TEST_F(LearnerRoleTest, ANonFiniteLossStopsUpdatesSnapshotsAndCheckpoints) {
  std::vector<WeightSnapshot> published;
  LearnerOptions o;
  o.publish = [&](const WeightSnapshot& w) {
    published.push_back(w);
    return Status::Ok();
  };
  o.publish_every = 1;
  auto learner = Make(o);
  learner->StartRl();
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(learner->Step(Phase::kTrain).ok());
  ASSERT_EQ(published.size(), 3u);
  auto good = learner->MakeCheckpoint();
  ASSERT_TRUE(good.ok()) << good.status().ToString();
  const std::string path = (dir_ / "learner.ckpt").string();
  ASSERT_TRUE(WriteLearnerCheckpoint(path, *good).ok());

  replay_.reward = 3e38f;
  Status failed;
  int steps = 0;
  while (failed.ok() && steps < 5) {
    ++steps;
    auto r = learner->Step(Phase::kTrain);
    if (!r.ok()) failed = r.status();
  }
  ASSERT_FALSE(failed.ok()) << "five updates on rewards of 3e38 kept finite losses";
  EXPECT_EQ(failed.code(), StatusCode::kFailedPrecondition);
  // A non-finite loss, or weights gone non-finite in an update whose loss was
  // still finite (refused at publish): either way the message says so.
  EXPECT_NE(failed.message().find("non-finite"), std::string::npos) << failed.ToString();
  ASSERT_TRUE(learner->poisoned().has_value());
  // Every snapshot that went out was finite: none from the poisoned update on.
  EXPECT_EQ(published.size(), static_cast<size_t>(3 + steps - 1));
  for (const WeightSnapshot& w : published) EXPECT_TRUE(nn::CheckFinite(w).ok());

  replay_.reward.reset();
  const uint64_t step = learner->learner_step();
  EXPECT_EQ(learner->Step(Phase::kTrain).status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(learner->learner_step(), step) << "a poisoned learner took another update";
  EXPECT_EQ(learner->Publish().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(published.size(), static_cast<size_t>(3 + steps - 1));
  EXPECT_EQ(learner->MakeCheckpoint().status().code(), StatusCode::kFailedPrecondition);

  // The writer itself refuses a non-finite network and leaves the file as it was.
  LearnerCheckpoint nan = *good;
  nan.mutable_critic()->mutable_tensors(0)->set_data(0, std::nanf(""));
  const Status refused = WriteLearnerCheckpoint(path, nan);
  EXPECT_EQ(refused.code(), StatusCode::kFailedPrecondition) << refused.ToString();
  auto reread = ReadLearnerCheckpoint(path);
  ASSERT_TRUE(reread.ok()) << reread.status().ToString();
  EXPECT_EQ(reread->SerializeAsString(), good->SerializeAsString());
}

}  // namespace
}  // namespace col::learner
