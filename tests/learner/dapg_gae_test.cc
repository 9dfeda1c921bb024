// GAE over complete trajectories equals a hand computation; episodes are split
// at their end flags; an open trajectory is refused; whitening.
#include <gtest/gtest.h>

#include "learner/dapg/gae.h"

namespace col::learner {
namespace {

TEST(DapgGaeTest, EqualsAHandComputation) {
  // Episode A: 3 steps, terminal. Episode B: 2 steps, ended by the time limit.
  const std::vector<uint8_t> terminal{0, 0, 1, 0, 0};
  const std::vector<uint8_t> truncated{0, 0, 0, 0, 1};
  auto episodes = SplitEpisodes(terminal, truncated);
  ASSERT_TRUE(episodes.ok()) << episodes.status().ToString();
  ASSERT_EQ(episodes->size(), 2u);
  EXPECT_EQ((*episodes)[0].begin, 0);
  EXPECT_EQ((*episodes)[0].end, 3);
  EXPECT_TRUE((*episodes)[0].terminal);
  EXPECT_EQ((*episodes)[1].begin, 3);
  EXPECT_EQ((*episodes)[1].end, 5);
  EXPECT_FALSE((*episodes)[1].terminal);

  Eigen::VectorXd r(5), v(5);
  r << 1, 2, 3, 4, 5;
  v << 0.5, 1.0, 1.5, 2.0, 3.0;
  const double g = 0.9, l = 0.8, gl = g * l;
  const Advantages a = ComputeGae(r, v, *episodes, g, l);

  // A: terminal, so the value after the last step is 0.
  const double d2 = 3 + g * 0 - 1.5;
  const double d1 = 2 + g * 1.5 - 1.0;
  const double d0 = 1 + g * 1.0 - 0.5;
  EXPECT_NEAR(a.advantage[2], d2, 1e-12);
  EXPECT_NEAR(a.advantage[1], d1 + gl * d2, 1e-12);
  EXPECT_NEAR(a.advantage[0], d0 + gl * d1 + gl * gl * d2, 1e-12);
  EXPECT_NEAR(a.returns[2], 3, 1e-12);
  EXPECT_NEAR(a.returns[1], 2 + g * 3, 1e-12);
  EXPECT_NEAR(a.returns[0], 1 + g * 2 + g * g * 3, 1e-12);
  // B: time limit, so the last state's value bootstraps (the authors' b[-1]).
  const double e1 = 5 + g * 3.0 - 3.0;
  const double e0 = 4 + g * 3.0 - 2.0;
  EXPECT_NEAR(a.advantage[4], e1, 1e-12);
  EXPECT_NEAR(a.advantage[3], e0 + gl * e1, 1e-12);
  // Returns do not bootstrap.
  EXPECT_NEAR(a.returns[4], 5, 1e-12);
  EXPECT_NEAR(a.returns[3], 4 + g * 5, 1e-12);
}

TEST(DapgGaeTest, AnOpenTrajectoryIsRefused) {
  auto episodes = SplitEpisodes({0, 1, 0}, {0, 0, 0});
  ASSERT_FALSE(episodes.ok());
  EXPECT_EQ(episodes.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(episodes.status().message().find("complete trajectories"), std::string::npos);
}

TEST(DapgGaeTest, WhitenGivesZeroMeanUnitStd) {
  Eigen::VectorXd x(4);
  x << 1, 2, 3, 10;
  const Eigen::VectorXd w = Whiten(x);
  EXPECT_NEAR(w.mean(), 0.0, 1e-12);
  EXPECT_NEAR(std::sqrt(w.array().square().mean()), 1.0, 1e-5);
  EXPECT_LT(w[0], w[1]);
}

}  // namespace
}  // namespace col::learner
