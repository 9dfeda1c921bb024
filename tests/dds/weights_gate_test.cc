// WeightsGate (idl/dds/dds_variable_client.h): which weight snapshots an actor
// takes, without DDS: only from the learner it matched, never a version far
// ahead, and a refused snapshot never locks out the real ones after it.
#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "idl/dds/dds_variable_client.h"

namespace col::dds {
namespace {

using Verdict = WeightsGate::Verdict;

const WriterId kLearner{"01.0f.11.11.00.00.00.00.01.00.00.00", "00.00.01.03"};
const WriterId kRogue{"01.0f.22.22.00.00.00.00.01.00.00.00", "00.00.01.03"};
const WriterId kRestartedLearner{"01.0f.33.33.00.00.00.00.01.00.00.00", "00.00.01.03"};
const auto kT0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);

TEST(WeightsGate, BindsToTheFirstWriterAndRefusesOthersWhileItIsMatched) {
  WeightsGate gate;
  const std::vector<WriterId> both = {kLearner, kRogue};
  EXPECT_EQ(gate.Judge(3, kLearner, both, kT0), Verdict::kTake);
  ASSERT_TRUE(gate.learner().has_value());
  EXPECT_EQ(*gate.learner(), kLearner);
  // The forged snapshot of the issue: version + 10^6 from a second participant.
  EXPECT_EQ(gate.Judge(3 + 1000000, kRogue, both, kT0), Verdict::kNotMatchedLearner);
  EXPECT_EQ(gate.Judge(4, kRogue, both, kT0), Verdict::kNotMatchedLearner);
  // The learner's next snapshot is still taken: nothing was locked out.
  EXPECT_EQ(gate.Judge(4, kLearner, both, kT0), Verdict::kTake);
  EXPECT_EQ(gate.newest_taken(), 4u);
  EXPECT_EQ(gate.Judge(4, kLearner, both, kT0), Verdict::kStale);
  EXPECT_EQ(gate.Judge(2, kLearner, both, kT0), Verdict::kStale);
}

TEST(WeightsGate, AVersionFarAheadIsRefusedFromANewWriter) {
  WeightsGate gate;
  EXPECT_EQ(gate.Judge(10, kLearner, {kLearner}, kT0), Verdict::kTake);
  // The learner is gone; a stranger claims a version 10^6 ahead.
  EXPECT_EQ(gate.Judge(10 + 1000000, kRogue, {kRogue}, kT0), Verdict::kFarAhead);
  EXPECT_EQ(gate.newest_taken(), 10u);
  EXPECT_EQ(*gate.learner(), kLearner);
  // A restarted learner resuming near the old version binds.
  EXPECT_EQ(gate.Judge(12, kRestartedLearner, {kRogue, kRestartedLearner}, kT0), Verdict::kTake);
  EXPECT_EQ(*gate.learner(), kRestartedLearner);
  EXPECT_EQ(gate.Judge(13, kRogue, {kRogue, kRestartedLearner}, kT0), Verdict::kNotMatchedLearner);
}

TEST(WeightsGate, TheBoundLearnerMayJumpAheadAfterAPartition) {
  WeightsGate gate;
  EXPECT_EQ(gate.Judge(1, kLearner, {kLearner}, kT0), Verdict::kTake);
  const uint64_t jump = 1 + WeightsGate::kMaxVersionAhead + 5;
  EXPECT_EQ(gate.Judge(jump, kLearner, {kLearner}, kT0), Verdict::kTake);
  EXPECT_EQ(gate.newest_taken(), jump);
}

TEST(WeightsGate, AtTheLimitIsStillBelieved) {
  WeightsGate gate;
  EXPECT_EQ(gate.Judge(5, kLearner, {kLearner}, kT0), Verdict::kTake);
  EXPECT_EQ(gate.Judge(5 + WeightsGate::kMaxVersionAhead, kRogue, {kRogue}, kT0), Verdict::kTake);
}

TEST(WeightsGate, AnotherWriterIsTakenOnceTheBoundLearnerFallsSilent) {
  // A killed learner stays matched for the participant lease (10 s); its
  // restarted successor publishes at once. Until the dead one has been silent
  // for kLearnerSilence it is refused, then it binds; the rogue that follows
  // is refused again.
  WeightsGate gate;
  const std::vector<WriterId> both = {kLearner, kRestartedLearner};
  EXPECT_EQ(gate.Judge(150, kLearner, {kLearner}, kT0), Verdict::kTake);
  const auto soon = kT0 + WeightsGate::kLearnerSilence - std::chrono::milliseconds(1);
  EXPECT_EQ(gate.Judge(120, kRestartedLearner, both, soon), Verdict::kNotMatchedLearner);
  EXPECT_EQ(*gate.learner(), kLearner);
  const auto silent = kT0 + WeightsGate::kLearnerSilence;
  EXPECT_EQ(gate.Judge(121, kRestartedLearner, both, silent), Verdict::kTake);
  EXPECT_EQ(*gate.learner(), kRestartedLearner);
  EXPECT_EQ(gate.newest_taken(), 121u);
  EXPECT_EQ(gate.Judge(122, kRogue, {kLearner, kRestartedLearner, kRogue}, silent),
            Verdict::kNotMatchedLearner);
  // A learner that keeps publishing is never displaced, however long the run.
  auto t = silent;
  for (int i = 0; i < 100; ++i) {
    t += std::chrono::seconds(1);
    EXPECT_EQ(gate.Judge(123 + i, kRestartedLearner, {kRestartedLearner, kRogue}, t),
              Verdict::kTake);
    EXPECT_EQ(gate.Judge(200 + i, kRogue, {kRestartedLearner, kRogue}, t),
              Verdict::kNotMatchedLearner);
  }
}

}  // namespace
}  // namespace col::dds
