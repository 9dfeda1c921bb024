// WeightsGate (idl/dds/dds_variable_client.h): which weight snapshots an actor
// takes, without DDS: only from the learner it matched, never a version far
// ahead, and a refused snapshot never locks out the real ones after it.
#include <gtest/gtest.h>

#include <vector>

#include "idl/dds/dds_variable_client.h"

namespace col::dds {
namespace {

using Verdict = WeightsGate::Verdict;

const WriterId kLearner{"01.0f.11.11.00.00.00.00.01.00.00.00", "00.00.01.03"};
const WriterId kRogue{"01.0f.22.22.00.00.00.00.01.00.00.00", "00.00.01.03"};
const WriterId kRestartedLearner{"01.0f.33.33.00.00.00.00.01.00.00.00", "00.00.01.03"};

TEST(WeightsGate, BindsToTheFirstWriterAndRefusesOthersWhileItIsMatched) {
  WeightsGate gate;
  const std::vector<WriterId> both = {kLearner, kRogue};
  EXPECT_EQ(gate.Judge(3, kLearner, both), Verdict::kTake);
  ASSERT_TRUE(gate.learner().has_value());
  EXPECT_EQ(*gate.learner(), kLearner);
  // The forged snapshot of the issue: version + 10^6 from a second participant.
  EXPECT_EQ(gate.Judge(3 + 1000000, kRogue, both), Verdict::kNotMatchedLearner);
  EXPECT_EQ(gate.Judge(4, kRogue, both), Verdict::kNotMatchedLearner);
  // The learner's next snapshot is still taken: nothing was locked out.
  EXPECT_EQ(gate.Judge(4, kLearner, both), Verdict::kTake);
  EXPECT_EQ(gate.newest_taken(), 4u);
  EXPECT_EQ(gate.Judge(4, kLearner, both), Verdict::kStale);
  EXPECT_EQ(gate.Judge(2, kLearner, both), Verdict::kStale);
}

TEST(WeightsGate, AVersionFarAheadIsRefusedFromANewWriter) {
  WeightsGate gate;
  EXPECT_EQ(gate.Judge(10, kLearner, {kLearner}), Verdict::kTake);
  // The learner is gone; a stranger claims a version 10^6 ahead.
  EXPECT_EQ(gate.Judge(10 + 1000000, kRogue, {kRogue}), Verdict::kFarAhead);
  EXPECT_EQ(gate.newest_taken(), 10u);
  EXPECT_EQ(*gate.learner(), kLearner);
  // A restarted learner resuming near the old version binds.
  EXPECT_EQ(gate.Judge(12, kRestartedLearner, {kRogue, kRestartedLearner}), Verdict::kTake);
  EXPECT_EQ(*gate.learner(), kRestartedLearner);
  EXPECT_EQ(gate.Judge(13, kRogue, {kRogue, kRestartedLearner}), Verdict::kNotMatchedLearner);
}

TEST(WeightsGate, TheBoundLearnerMayJumpAheadAfterAPartition) {
  WeightsGate gate;
  EXPECT_EQ(gate.Judge(1, kLearner, {kLearner}), Verdict::kTake);
  const uint64_t jump = 1 + WeightsGate::kMaxVersionAhead + 5;
  EXPECT_EQ(gate.Judge(jump, kLearner, {kLearner}), Verdict::kTake);
  EXPECT_EQ(gate.newest_taken(), jump);
}

TEST(WeightsGate, AtTheLimitIsStillBelieved) {
  WeightsGate gate;
  EXPECT_EQ(gate.Judge(5, kLearner, {kLearner}), Verdict::kTake);
  EXPECT_EQ(gate.Judge(5 + WeightsGate::kMaxVersionAhead, kRogue, {kRogue}), Verdict::kTake);
}

}  // namespace
}  // namespace col::dds
