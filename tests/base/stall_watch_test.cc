// StallWatch and RunGapWatch (idl/base/stall_watch.h) on a made-up clock: a
// stall is reported once, its end once with its length, and a process that did
// not run is noticed on its next tick.
#include "idl/base/stall_watch.h"

#include <gtest/gtest.h>

namespace col {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
const auto kT0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);

TEST(StallWatch, ReportsAStallOnceAndItsEndWithItsLength) {
  StallWatch w(milliseconds(5000), kT0);
  EXPECT_FALSE(w.StalledNow(kT0 + milliseconds(4999)));
  EXPECT_FALSE(w.Arrived(kT0 + seconds(4)).has_value()) << "no stall had been reported";
  // Counting restarts at each arrival.
  EXPECT_FALSE(w.StalledNow(kT0 + milliseconds(8999)));
  EXPECT_TRUE(w.StalledNow(kT0 + seconds(9)));
  EXPECT_TRUE(w.stalled());
  for (int s = 10; s < 40; ++s) EXPECT_FALSE(w.StalledNow(kT0 + seconds(s))) << "once per stall";
  const auto back = w.Arrived(kT0 + seconds(40));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, seconds(36));
  EXPECT_FALSE(w.stalled());
  // The next stall is a new one.
  EXPECT_FALSE(w.StalledNow(kT0 + milliseconds(44999)));
  EXPECT_TRUE(w.StalledNow(kT0 + seconds(45)));
}

TEST(StallWatch, ResetForgetsAStallInProgress) {
  StallWatch w(milliseconds(1000), kT0);
  EXPECT_TRUE(w.StalledNow(kT0 + seconds(2)));
  w.Reset(kT0 + seconds(3));
  EXPECT_FALSE(w.stalled());
  EXPECT_FALSE(w.Arrived(kT0 + seconds(3)).has_value());
  EXPECT_EQ(w.missing_for(kT0 + seconds(5)), seconds(2));
}

TEST(RunGapWatch, NoticesATickLongAfterThePreviousOne) {
  RunGapWatch g(milliseconds(5000), kT0);
  for (int i = 1; i <= 100; ++i) EXPECT_FALSE(g.Tick(kT0 + milliseconds(10 * i)).has_value());
  const auto gap = g.Tick(kT0 + milliseconds(1000) + seconds(30));
  ASSERT_TRUE(gap.has_value());
  EXPECT_EQ(*gap, seconds(30));
  EXPECT_FALSE(g.Tick(kT0 + milliseconds(1010) + seconds(30)).has_value());
}

}  // namespace
}  // namespace col
