#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "replay/selectors/fixed_ratio.h"
#include "replay/selectors/prioritized.h"
#include "replay/selectors/queue.h"
#include "replay/selectors/registry.h"
#include "replay/selectors/uniform.h"
#include "tests/replay/test_util.h"

namespace col::replay {
namespace {

int Count(const std::vector<Selection>& s, BufferKind kind) {
  int n = 0;
  for (const Selection& x : s) n += x.buffer == kind;
  return n;
}

TEST(FixedRatioSelectorTest, ExactRatioInEveryBatchIncludingOddSizesAndSmallBuffers) {
  Rng rng(1);
  std::vector<Selection> out;
  for (double ratio : {0.25, 0.1, 0.5, 1.0 / 3, 0.0, 1.0}) {
    FixedRatioSelector sel({.expert_fraction = ratio});
    for (int n : {1, 2, 3, 7, 64, 127, 511, 512, 513}) {
      for (BufferSizes sizes : {BufferSizes{1, 1}, BufferSizes{3, 2}, BufferSizes{1000, 500000}}) {
        ASSERT_TRUE(sel.CheckReady(n, false, sizes).ok());
        sel.Select(n, false, sizes, rng, &out);
        ASSERT_EQ(static_cast<int>(out.size()), n);
        const int expert = static_cast<int>(std::lround(ratio * n));
        ASSERT_EQ(Count(out, BUFFER_EXPERT), expert) << "ratio " << ratio << " n " << n;
        ASSERT_EQ(Count(out, BUFFER_AGENT), n - expert);
        for (const Selection& s : out) {
          const int64_t size = s.buffer == BUFFER_EXPERT ? sizes.expert : sizes.agent;
          ASSERT_GE(s.slot, 0);
          ASSERT_LT(s.slot, size);
          ASSERT_FLOAT_EQ(s.probability, 1.0f / static_cast<float>(size));
          ASSERT_EQ(s.weight, 1.0f);
        }
      }
    }
  }
  FixedRatioSelector paper({});
  EXPECT_EQ(paper.ExpertCount(512), 128);
}

TEST(FixedRatioSelectorTest, ExpertOnlyIsAllExpertAndEmptyBuffersAreReported) {
  FixedRatioSelector sel({});
  Rng rng(2);
  std::vector<Selection> out;
  EXPECT_TRUE(sel.CheckReady(512, true, {5, 0}).ok());
  sel.Select(512, true, {5, 0}, rng, &out);
  EXPECT_EQ(Count(out, BUFFER_EXPERT), 512);
  const Status no_agent = sel.CheckReady(512, false, {5, 0});
  EXPECT_EQ(no_agent.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(no_agent.message().find("agent buffer is empty"), std::string::npos);
  const Status no_expert = sel.CheckReady(512, false, {0, 5});
  EXPECT_NE(no_expert.message().find("expert buffer is empty"), std::string::npos);
}

TEST(FixedRatioSelectorTest, UniformWithinEachBuffer) {
  FixedRatioSelector sel({.expert_fraction = 0.5});
  Rng rng(3);
  std::vector<Selection> out;
  std::map<std::pair<int, int64_t>, int> counts;
  const int batches = 2000;
  for (int b = 0; b < batches; ++b) {
    sel.Select(100, false, {4, 10}, rng, &out);
    for (const Selection& s : out) ++counts[{s.buffer, s.slot}];
  }
  // 100k expert draws over 4 slots and 100k agent draws over 10 slots.
  for (int64_t i = 0; i < 4; ++i) EXPECT_NEAR((counts[{BUFFER_EXPERT, i}]), 25000, 5 * 137);
  for (int64_t i = 0; i < 10; ++i) EXPECT_NEAR((counts[{BUFFER_AGENT, i}]), 10000, 5 * 95);
}

TEST(UniformSelectorTest, OnePoolOfExpertAndAgent) {
  UniformSelector sel;
  Rng rng(4);
  std::vector<Selection> out;
  int expert = 0, total = 0;
  for (int b = 0; b < 1000; ++b) {
    sel.Select(100, false, {25, 75}, rng, &out);
    expert += Count(out, BUFFER_EXPERT);
    total += 100;
    for (const Selection& s : out) ASSERT_FLOAT_EQ(s.probability, 0.01f);
  }
  // Binomial(100000, 0.25): std 137.
  EXPECT_NEAR(expert, total / 4, 5 * 137);
  EXPECT_EQ(sel.CheckReady(1, false, {0, 0}).code(), StatusCode::kFailedPrecondition);
  sel.Select(50, true, {25, 75}, rng, &out);
  EXPECT_EQ(Count(out, BUFFER_EXPERT), 50);
}

// Chi-square statistic of observed counts against expected probabilities.
double ChiSquare(const std::vector<double>& observed, const std::vector<double>& p, double n) {
  double chi = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const double e = n * p[i];
    chi += (observed[i] - e) * (observed[i] - e) / e;
  }
  return chi;
}

TEST(PrioritizedSelectorTest, SamplingFrequenciesMatchPriorities) {
  PrioritizedConfig config;  // alpha 0.3, beta 1, eps 1e-6
  PrioritizedSelector sel(config);
  // 3 expert and 7 agent items with priorities 1..10.
  for (int64_t i = 0; i < 3; ++i) sel.Inserted(BUFFER_EXPERT, i, static_cast<uint64_t>(i));
  for (int64_t i = 0; i < 7; ++i) sel.Inserted(BUFFER_AGENT, i, static_cast<uint64_t>(10 + i));
  std::vector<double> p(10);
  double z = 0.0;
  for (int k = 0; k < 10; ++k) {
    const BufferKind b = k < 3 ? BUFFER_EXPERT : BUFFER_AGENT;
    const int64_t slot = k < 3 ? k : k - 3;
    sel.UpdatePriority(b, slot, static_cast<float>(k + 1));
    p[static_cast<size_t>(k)] = std::pow(k + 1 + 1e-6, 0.3);
    z += p[static_cast<size_t>(k)];
  }
  for (double& x : p) x /= z;
  Rng rng(5);
  std::vector<Selection> out;
  std::vector<double> observed(10, 0.0);
  const int batches = 4000, n = 25;
  for (int b = 0; b < batches; ++b) {
    sel.Select(n, false, {3, 7}, rng, &out);
    for (const Selection& s : out) {
      const int k =
          s.buffer == BUFFER_EXPERT ? static_cast<int>(s.slot) : 3 + static_cast<int>(s.slot);
      observed[static_cast<size_t>(k)] += 1;
      ASSERT_NEAR(s.probability, p[static_cast<size_t>(k)], 1e-6);
    }
  }
  // 9 degrees of freedom: P(chi2 > 27.9) = 0.001 for independent draws;
  // stratified draws only lower the statistic.
  EXPECT_LT(ChiSquare(observed, p, batches * n), 27.9);
}

TEST(PrioritizedSelectorTest, ZeroPriorityItemsAreAlmostNeverDrawn) {
  PrioritizedSelector sel({.alpha = 1.0});
  for (int64_t i = 0; i < 4; ++i) sel.Inserted(BUFFER_AGENT, i, static_cast<uint64_t>(i));
  sel.UpdatePriority(BUFFER_AGENT, 0, 0.0f);  // p = epsilon only
  Rng rng(6);
  std::vector<Selection> out;
  int zero = 0;
  for (int b = 0; b < 1000; ++b) {
    sel.Select(30, false, {0, 4}, rng, &out);
    for (const Selection& s : out) zero += s.slot == 0;
  }
  // P(item 0) = 1e-6 / (3 + 1e-6): expected 0.01 draws in 30000.
  EXPECT_LE(zero, 1);
}

TEST(PrioritizedSelectorTest, ImportanceWeightsAreNormalisedByTheBatchMax) {
  PrioritizedConfig config;
  config.alpha = 1.0;
  config.beta = 0.5;
  PrioritizedSelector sel(config);
  for (int64_t i = 0; i < 4; ++i) sel.Inserted(BUFFER_AGENT, i, static_cast<uint64_t>(i));
  for (int64_t i = 0; i < 4; ++i) sel.UpdatePriority(BUFFER_AGENT, i, static_cast<float>(i + 1));
  Rng rng(7);
  std::vector<Selection> out;
  for (int b = 0; b < 50; ++b) {
    sel.Select(16, false, {0, 4}, rng, &out);
    double max_w = 0.0;
    for (const Selection& s : out) max_w = std::max(max_w, std::pow(4.0 * s.probability, -0.5));
    float largest = 0.0f;
    for (const Selection& s : out) {
      const double p = (s.slot + 1 + 1e-6) / (10 + 4e-6);
      ASSERT_NEAR(s.probability, p, 1e-6);
      ASSERT_NEAR(s.weight, std::pow(4.0 * p, -0.5) / max_w, 1e-5);
      largest = std::max(largest, s.weight);
    }
    ASSERT_FLOAT_EQ(largest, 1.0f);
  }
}

TEST(PrioritizedSelectorTest, NewItemsGetTheMaxPriorityAndBetaAnneals) {
  PrioritizedConfig config;
  config.beta = 0.4;
  config.beta_final = 1.0;
  config.beta_anneal_batches = 10;
  config.expert_bonus = 0.5;
  PrioritizedSelector sel(config);
  sel.Inserted(BUFFER_EXPERT, 0, 1);
  EXPECT_DOUBLE_EQ(sel.Priority(BUFFER_EXPERT, 0), 1.0);
  sel.UpdatePriority(BUFFER_EXPERT, 0, 4.0f);
  EXPECT_NEAR(sel.Priority(BUFFER_EXPERT, 0), 4.5, 1e-6);  // bonus added for expert items
  sel.Inserted(BUFFER_AGENT, 0, 2);
  EXPECT_NEAR(sel.Priority(BUFFER_AGENT, 0), 4.5, 1e-6);
  sel.UpdatePriority(BUFFER_AGENT, 0, 1.0f);
  EXPECT_NEAR(sel.Priority(BUFFER_AGENT, 0), 1.0, 1e-5);  // no bonus for agent items
  Rng rng(8);
  std::vector<Selection> out;
  EXPECT_DOUBLE_EQ(sel.CurrentBeta(), 0.4);
  for (int i = 0; i < 5; ++i) sel.Select(4, false, {1, 1}, rng, &out);
  EXPECT_NEAR(sel.CurrentBeta(), 0.7, 1e-12);
  for (int i = 0; i < 20; ++i) sel.Select(4, false, {1, 1}, rng, &out);
  EXPECT_DOUBLE_EQ(sel.CurrentBeta(), 1.0);
}

TEST(PrioritizedSelectorTest, ReusedAgentSlotTakesTheNewItemsPriority) {
  PrioritizedSelector sel({});
  sel.Inserted(BUFFER_AGENT, 0, 1);
  sel.Inserted(BUFFER_AGENT, 1, 2);
  sel.UpdatePriority(BUFFER_AGENT, 0, 9.0f);
  sel.UpdatePriority(BUFFER_AGENT, 1, 0.1f);
  sel.Inserted(BUFFER_AGENT, 1, 3);  // evicts item 2: slot 1 gets the max priority
  EXPECT_NEAR(sel.Priority(BUFFER_AGENT, 1), 9.0 + 1e-6, 1e-5);
}

TEST(QueueSelectorTest, EachItemOnceInInsertionOrder) {
  QueueSelector sel;
  Rng rng(9);
  std::vector<Selection> out;
  // A ring of capacity 4: items 0..5 go to slots 0,1,2,3,0,1.
  for (int64_t i = 0; i < 3; ++i) sel.Inserted(BUFFER_AGENT, i, static_cast<uint64_t>(i));
  ASSERT_TRUE(sel.CheckReady(2, false, {0, 3}).ok());
  sel.Select(2, false, {0, 3}, rng, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].slot, 0);
  EXPECT_EQ(out[1].slot, 1);
  EXPECT_EQ(sel.CheckReady(2, false, {0, 3}).code(), StatusCode::kFailedPrecondition);
  sel.Inserted(BUFFER_AGENT, 3, 3);
  sel.Inserted(BUFFER_AGENT, 0, 4);
  sel.Inserted(BUFFER_AGENT, 1, 5);
  EXPECT_EQ(sel.pending(), 4);
  EXPECT_EQ(sel.dropped(), 0u);
  sel.Select(3, false, {0, 4}, rng, &out);
  EXPECT_EQ(out[0].slot, 2);
  EXPECT_EQ(out[1].slot, 3);
  EXPECT_EQ(out[2].slot, 0);
  // Slot 1 (item 5) pending; two more inserts overwrite slots 2 and 3 (sampled),
  // then slot 0 (sampled), then slot 1: item 5 is dropped unsampled.
  for (int64_t s : {2, 3, 0, 1}) sel.Inserted(BUFFER_AGENT, s, 10 + static_cast<uint64_t>(s));
  EXPECT_EQ(sel.dropped(), 1u);
  EXPECT_EQ(sel.pending(), 4);
  sel.Select(4, false, {0, 4}, rng, &out);
  EXPECT_EQ(out[0].slot, 2);
  EXPECT_EQ(out[3].slot, 1);
}

TEST(SelectorRegistryTest, NamesAndBadFields) {
  for (const char* name : {"fixed_ratio", "uniform", "prioritized", "queue"}) {
    SelectorConfig c;
    c.name = name;
    auto s = MakeSelector(c);
    ASSERT_TRUE(s.ok()) << name;
    EXPECT_EQ((*s)->name(), name);
  }
  SelectorConfig bad;
  bad.name = "reservoir";
  EXPECT_NE(MakeSelector(bad).status().message().find("known: fixed_ratio"), std::string::npos);
  bad.name = "fixed_ratio";
  bad.fixed_ratio.expert_fraction = 1.5;
  EXPECT_NE(MakeSelector(bad).status().message().find("expert_fraction"), std::string::npos);
  bad.name = "prioritized";
  bad.prioritized.epsilon = 0;
  EXPECT_NE(MakeSelector(bad).status().message().find("epsilon"), std::string::npos);
}

}  // namespace
}  // namespace col::replay
