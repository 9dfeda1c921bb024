#include "actors/credit_gate.h"

#include <gtest/gtest.h>

namespace col::actors {
namespace {

using Clock = CreditGate::Clock;
using std::chrono::milliseconds;

// Credit as col-replay sends it: `actor` listed with its processed count and limit.
InsertCredit Credit(uint32_t actor, uint64_t processed, uint64_t limit, uint32_t active = 1,
                    uint64_t capacity = 200) {
  InsertCredit m;
  m.set_credit_steps(limit - processed);
  m.set_capacity_steps(capacity);
  m.set_active_actors(active);
  ActorCredit* a = m.add_actors();
  a->set_actor_id(actor);
  a->set_processed_steps(processed);
  a->set_limit_steps(limit);
  m.set_new_actor_limit_steps(7);
  return m;
}

TEST(CreditGateTest, WithoutCreditEveryStepGoesThrough) {
  CreditGate gate(3, {});
  const auto t0 = Clock::now();
  EXPECT_EQ(gate.pacing(t0), Pacing::kNone);
  EXPECT_TRUE(gate.MayStep(1000000, 1, t0));
  EXPECT_FALSE(gate.paused());
}

TEST(CreditGateTest, StepsUpToTheLimitThenPauses) {
  CreditGate gate(3, {});
  const auto t0 = Clock::now();
  gate.Update(Credit(3, 100, 150), t0);
  EXPECT_EQ(gate.pacing(t0), Pacing::kCredit);
  EXPECT_TRUE(gate.MayStep(140, 10, t0));   // 150 after these steps: at the limit
  EXPECT_FALSE(gate.MayStep(141, 10, t0));  // one over
  EXPECT_TRUE(gate.paused());
  EXPECT_EQ(gate.Available(141), 9);
}

TEST(CreditGateTest, APausedActorResumesOnlyWithEnoughCredit) {
  // resume 64, but half of the share of a capacity of 200 among 4 actors is 25.
  CreditGate gate(3, CreditGateConfig{.resume_steps = 64});
  const auto t0 = Clock::now();
  gate.Update(Credit(3, 0, 10, 4), t0);
  EXPECT_TRUE(gate.MayStep(9, 1, t0));
  EXPECT_FALSE(gate.MayStep(10, 1, t0));
  gate.Update(Credit(3, 10, 30, 4), t0);
  EXPECT_FALSE(gate.MayStep(10, 1, t0));  // 20 granted, 25 needed to resume
  gate.Update(Credit(3, 10, 35, 4), t0);
  EXPECT_TRUE(gate.MayStep(10, 1, t0));  // 25
  EXPECT_TRUE(gate.MayStep(33, 1, t0));  // running again: one step at a time
  // Alone, the cap is 64 (half of 200 is 100).
  gate.Update(Credit(3, 34, 34, 1), t0);
  EXPECT_FALSE(gate.MayStep(34, 1, t0));
  gate.Update(Credit(3, 34, 97, 1), t0);
  EXPECT_FALSE(gate.MayStep(34, 1, t0));  // 63
  gate.Update(Credit(3, 34, 98, 1), t0);
  EXPECT_TRUE(gate.MayStep(34, 1, t0));
}

TEST(CreditGateTest, AnUnlistedActorUsesTheNewcomersLimit) {
  CreditGate gate(9, {});
  const auto t0 = Clock::now();
  gate.Update(Credit(3, 0, 100), t0);  // new_actor_limit 7
  EXPECT_EQ(gate.Available(0), 7);
  EXPECT_TRUE(gate.MayStep(0, 7, t0));
  EXPECT_FALSE(gate.MayStep(1, 7, t0));
}

// A replay restarted from a checkpoint does not list an actor that has sent a lot
// before: only its open steps count against the newcomer's share, so it steps and
// its next chunk (which says how many came before it) puts it on the list.
TEST(CreditGateTest, AnActorWithHistoryUnlistedByARestartedReplayStillGetsTheNewcomersShare) {
  CreditGate gate(9, {}, /*incarnation=*/55);
  const auto t0 = Clock::now();
  gate.Update(Credit(3, 0, 100), t0);  // new_actor_limit 7
  EXPECT_EQ(gate.Available(50000, 49998), 5);
  EXPECT_TRUE(gate.MayStep(50000, 5, t0, 49998));
  EXPECT_FALSE(gate.MayStep(50000, 6, t0, 49998));
  // Listed for another incarnation of actor 9 (the process before a restart): not this one's.
  InsertCredit m = Credit(9, 1000, 1100);
  m.mutable_actors(0)->set_incarnation(54);
  gate.Update(m, t0);
  EXPECT_EQ(gate.Grant(), nullptr);
  EXPECT_EQ(gate.Available(10, 10), 7);
  m.mutable_actors(0)->set_incarnation(55);
  gate.Update(m, t0);
  ASSERT_NE(gate.Grant(), nullptr);
  EXPECT_EQ(gate.Available(1050, 1050), 50);
}

TEST(CreditGateTest, StaleCreditFallsBackToUnpacedSteppingWhenAskedTo) {
  CreditGate gate(3, CreditGateConfig{.stale_after = milliseconds(500), .pause_when_lost = false});
  const auto t0 = Clock::now();
  gate.Update(Credit(3, 0, 0), t0);
  EXPECT_FALSE(gate.MayStep(0, 1, t0 + milliseconds(400)));
  EXPECT_EQ(gate.pacing(t0 + milliseconds(600)), Pacing::kNone);
  EXPECT_TRUE(gate.MayStep(0, 1, t0 + milliseconds(600)));
  EXPECT_FALSE(gate.paused());
}

// By default credit that came and stopped (the replay died or was stopped) pauses
// the actor until credit comes again, however much it was granted before.
TEST(CreditGateTest, CreditThatStopsComingPausesUntilItIsBack) {
  CreditGate gate(3, CreditGateConfig{.stale_after = milliseconds(500)});
  const auto t0 = Clock::now();
  gate.Update(Credit(3, 0, 1000), t0);
  EXPECT_TRUE(gate.MayStep(0, 1, t0 + milliseconds(400)));
  EXPECT_EQ(gate.pacing(t0 + milliseconds(600)), Pacing::kLost);
  EXPECT_FALSE(gate.MayStep(0, 1, t0 + milliseconds(600)));
  EXPECT_TRUE(gate.paused());
  EXPECT_EQ(PacingName(Pacing::kLost), "lost");
  gate.Update(Credit(3, 0, 1000), t0 + milliseconds(700));
  EXPECT_TRUE(gate.MayStep(0, 1, t0 + milliseconds(700)));
}

TEST(CreditGateTest, UnlimitedInsertsAreNotPaced) {
  CreditGate gate(3, {});
  const auto t0 = Clock::now();
  InsertCredit m;
  m.set_unlimited(true);
  gate.Update(m, t0);
  EXPECT_EQ(gate.pacing(t0), Pacing::kUnlimited);
  EXPECT_TRUE(gate.MayStep(123456, 8, t0));
  EXPECT_EQ(PacingName(Pacing::kUnlimited), "unlimited");
}

}  // namespace
}  // namespace col::actors
