#include "replay/sum_tree.h"

#include <gtest/gtest.h>

#include <random>

namespace col::replay {
namespace {

TEST(SumTreeTest, TotalsFollowUpdates) {
  SumTree tree;
  tree.Grow(5);
  for (int i = 0; i < 5; ++i) tree.Set(i, i + 1.0);
  EXPECT_DOUBLE_EQ(tree.total(), 15.0);
  tree.Set(2, 0.5);
  EXPECT_DOUBLE_EQ(tree.total(), 12.5);
  EXPECT_DOUBLE_EQ(tree.Get(2), 0.5);
}

TEST(SumTreeTest, FindReturnsTheLeafWhosePrefixRangeHoldsTheMass) {
  SumTree tree;
  tree.Grow(4);
  // Prefix ranges: [0,1) [1,3) [3,3) (empty) [3,7).
  tree.Set(0, 1.0);
  tree.Set(1, 2.0);
  tree.Set(2, 0.0);
  tree.Set(3, 4.0);
  EXPECT_EQ(tree.Find(0.0), 0);
  EXPECT_EQ(tree.Find(0.999), 0);
  EXPECT_EQ(tree.Find(1.0), 1);
  EXPECT_EQ(tree.Find(2.999), 1);
  EXPECT_EQ(tree.Find(3.0), 3);  // never the empty leaf 2
  EXPECT_EQ(tree.Find(6.999), 3);
  // Past the total (rounding): the last positive leaf.
  EXPECT_EQ(tree.Find(7.0), 3);
  EXPECT_EQ(tree.Find(100.0), 3);
}

TEST(SumTreeTest, GrowKeepsValuesAndMatchesALinearScan) {
  SumTree tree;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> values;
  for (int n : {1, 3, 17, 64, 1000}) {
    tree.Grow(n);
    while (static_cast<int>(values.size()) < n) {
      values.push_back(u(rng) < 0.1 ? 0.0 : u(rng));
      tree.Set(static_cast<int64_t>(values.size()) - 1, values.back());
    }
    double total = 0.0;
    for (double v : values) total += v;
    ASSERT_NEAR(tree.total(), total, 1e-9);
    for (int q = 0; q < 200; ++q) {
      const double mass = u(rng) * total;
      double prefix = 0.0;
      int64_t expected = 0;
      for (size_t i = 0; i < values.size(); ++i) {
        if (mass < prefix + values[i]) {
          expected = static_cast<int64_t>(i);
          break;
        }
        prefix += values[i];
      }
      ASSERT_EQ(tree.Find(mass), expected) << "n " << n << " mass " << mass;
    }
  }
}

}  // namespace
}  // namespace col::replay
