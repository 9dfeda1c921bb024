// WeightsHold: a due snapshot waits for the previous one's acknowledgment, at
// most max_hold, and the waits and timeouts are counted.
#include "learner/service/weights_hold.h"

#include <gtest/gtest.h>

namespace col::learner {
namespace {

using std::chrono::milliseconds;
using Clock = WeightsHold::Clock;

TEST(WeightsHoldTest, TheFirstSnapshotGoesAtOnceAndNothingIsAskedBeforeIt) {
  WeightsHold hold(milliseconds(1000));
  int asked = 0;
  EXPECT_TRUE(hold.Ready(Clock::now(), [&] { return ++asked, false; }));
  EXPECT_EQ(asked, 0);
}

TEST(WeightsHoldTest, ADueSnapshotWaitsForTheAcknowledgmentOfThePreviousOne) {
  WeightsHold hold(milliseconds(1000));
  const auto t0 = Clock::now();
  hold.Published(t0);
  bool acked = false;
  EXPECT_FALSE(hold.Ready(t0 + milliseconds(10), [&] { return acked; }));
  EXPECT_FALSE(hold.Ready(t0 + milliseconds(20), [&] { return acked; }));
  acked = true;
  EXPECT_TRUE(hold.Ready(t0 + milliseconds(30), [&] { return acked; }));
  EXPECT_EQ(hold.held(), 1u) << "one snapshot waited (asked twice)";
  EXPECT_EQ(hold.timeouts(), 0u);
  // Acknowledged once, it is not asked again until the next one goes out.
  int asked = 0;
  EXPECT_TRUE(hold.Ready(t0 + milliseconds(40), [&] { return ++asked, false; }));
  EXPECT_EQ(asked, 0);
}

TEST(WeightsHoldTest, AnUnacknowledgedSnapshotHoldsTheNextAtMostMaxHold) {
  WeightsHold hold(milliseconds(500));
  const auto t0 = Clock::now();
  hold.Published(t0);
  EXPECT_FALSE(hold.Ready(t0 + milliseconds(499), [] { return false; }));
  EXPECT_TRUE(hold.Ready(t0 + milliseconds(500), [] { return false; }));
  EXPECT_EQ(hold.timeouts(), 1u);
  hold.Published(t0 + milliseconds(500));
  EXPECT_FALSE(hold.Ready(t0 + milliseconds(600), [] { return false; }));
  EXPECT_EQ(hold.held(), 2u);
}

TEST(WeightsHoldTest, AZeroHoldNeverWaitsNorAsks) {
  WeightsHold hold(milliseconds(0));
  const auto t0 = Clock::now();
  hold.Published(t0);
  int asked = 0;
  EXPECT_TRUE(hold.Ready(t0, [&] { return ++asked, false; }));
  EXPECT_EQ(asked, 0);
  EXPECT_EQ(hold.held(), 0u);
}

}  // namespace
}  // namespace col::learner
