#include "replay/insert_credit.h"

#include <gtest/gtest.h>

namespace col::replay {
namespace {

using Clock = CreditLedger::Clock;
using std::chrono::milliseconds;

const ActorCredit* Find(const InsertCredit& m, uint32_t actor) {
  for (const ActorCredit& a : m.actors()) {
    if (a.actor_id() == actor) return &a;
  }
  return nullptr;
}

// Chunk `sequence` of `actor` with `steps` transitions after `before` sent earlier.
TransitionChunk Chunk(uint32_t actor, uint64_t sequence, uint64_t before, uint32_t steps,
                      uint64_t incarnation = 0) {
  TransitionChunk c;
  c.set_actor_id(actor);
  c.set_sequence(sequence);
  c.set_steps_before(before);
  c.set_num_steps(steps);
  c.set_incarnation(incarnation);
  return c;
}

ReplayTable::Credit Limited(int64_t steps, int64_t capacity) {
  return {.unlimited = false, .steps = steps, .capacity = capacity};
}

TEST(CreditLedgerTest, UnlimitedInsertsGrantNoPacing) {
  CreditLedger ledger;
  const InsertCredit m = ledger.Grant(ReplayTable::Credit{}, Clock::now());
  EXPECT_TRUE(m.unlimited());
  EXPECT_EQ(m.actors_size(), 0);
}

TEST(CreditLedgerTest, ActiveActorsShareTheCreditOnTopOfWhatWasProcessed) {
  CreditLedger ledger;
  const auto t0 = Clock::now();
  ledger.Processed(Chunk(1, 0, 0, 64), t0);
  ledger.Processed(Chunk(1, 1, 64, 64), t0);
  ledger.Processed(Chunk(2, 0, 0, 30), t0);
  const InsertCredit m = ledger.Grant(Limited(101, 200), t0);
  EXPECT_FALSE(m.unlimited());
  EXPECT_EQ(m.credit_steps(), 101u);
  EXPECT_EQ(m.capacity_steps(), 200u);
  EXPECT_EQ(m.active_actors(), 2u);
  ASSERT_NE(Find(m, 1), nullptr);
  ASSERT_NE(Find(m, 2), nullptr);
  EXPECT_EQ(Find(m, 1)->processed_steps(), 128u);
  EXPECT_EQ(Find(m, 1)->limit_steps(), 128u + 50u);
  EXPECT_EQ(Find(m, 2)->limit_steps(), 30u + 50u);
  // The grants together never exceed the credit: no insert has to wait.
  uint64_t granted = 0;
  for (const ActorCredit& a : m.actors()) granted += a.limit_steps() - a.processed_steps();
  EXPECT_LE(granted, m.credit_steps());
  // A newcomer would be the third.
  EXPECT_EQ(m.new_actor_limit_steps(), 101u / 3);
}

// Actors that are up (matched transition writers) but sent nothing yet share the
// credit from the start: the first one cannot take it all before the others step.
TEST(CreditLedgerTest, ConnectedActorsShareBeforeTheySend) {
  CreditLedger ledger;
  const auto t0 = Clock::now();
  InsertCredit m = ledger.Grant(Limited(1000, 1000), t0, /*connected=*/2);
  EXPECT_EQ(m.active_actors(), 2u);
  EXPECT_EQ(m.new_actor_limit_steps(), 500u);
  // Without the count the first newcomer would get it all.
  EXPECT_EQ(ledger.Grant(Limited(1000, 1000), t0).new_actor_limit_steps(), 1000u);
  // One of the two has sent: it and the one still starting get half each.
  ledger.Processed(Chunk(1, 0, 0, 100), t0);
  m = ledger.Grant(Limited(900, 1000), t0, 2);
  EXPECT_EQ(m.active_actors(), 2u);
  EXPECT_EQ(Find(m, 1)->limit_steps(), 100u + 450u);
  EXPECT_EQ(m.new_actor_limit_steps(), 450u);
  // More active actors than writers (one went away, not timed out yet): the active count wins.
  ledger.Processed(Chunk(2, 0, 0, 10), t0);
  ledger.Processed(Chunk(3, 0, 0, 10), t0);
  m = ledger.Grant(Limited(900, 1000), t0, 2);
  EXPECT_EQ(m.active_actors(), 3u);
  EXPECT_EQ(Find(m, 1)->limit_steps(), 100u + 300u);
  EXPECT_EQ(m.new_actor_limit_steps(), 900u / 4);
}

TEST(CreditLedgerTest, IdleActorsStopSharingButKeepTheirCount) {
  CreditLedger ledger(CreditLedgerConfig{.actor_timeout = milliseconds(1000)});
  const auto t0 = Clock::now();
  ledger.Processed(Chunk(1, 0, 0, 10), t0);
  ledger.Processed(Chunk(2, 0, 0, 20), t0);
  ledger.Processed(Chunk(2, 1, 20, 20), t0 + milliseconds(1500));
  const InsertCredit m = ledger.Grant(Limited(90, 200), t0 + milliseconds(1600));
  EXPECT_EQ(m.active_actors(), 1u);
  EXPECT_EQ(Find(m, 2)->limit_steps(), 40u + 90u);
  // The idle one keeps its cumulative count and gets a newcomer's share.
  EXPECT_EQ(Find(m, 1)->processed_steps(), 10u);
  EXPECT_EQ(Find(m, 1)->limit_steps(), 10u + 45u);
}

TEST(CreditLedgerTest, SequenceZeroRestartsAnActorsCount) {
  CreditLedger ledger;
  const auto t0 = Clock::now();
  ledger.Processed(Chunk(7, 0, 0, 64), t0);
  ledger.Processed(Chunk(7, 1, 64, 64), t0);
  ledger.Processed(Chunk(7, 0, 0, 5), t0);  // the actor process was restarted
  const InsertCredit m = ledger.Grant(Limited(10, 200), t0);
  EXPECT_EQ(Find(m, 7)->processed_steps(), 5u);
  EXPECT_EQ(Find(m, 7)->limit_steps(), 15u);
}

// A chunk lost on the way (or sent before a replay restart) does not hold an
// actor's count back: the next one says how many came before it.
TEST(CreditLedgerTest, ALostChunkDoesNotHoldTheCountBack) {
  CreditLedger ledger;
  const auto t0 = Clock::now();
  ledger.Processed(Chunk(4, 0, 0, 64, 99), t0);
  // Sequences 1 and 2 never arrive.
  ledger.Processed(Chunk(4, 3, 192, 64, 99), t0);
  InsertCredit m = ledger.Grant(Limited(10, 200), t0);
  EXPECT_EQ(Find(m, 4)->processed_steps(), 256u);
  // Sent again later, they change nothing.
  ledger.Processed(Chunk(4, 1, 64, 64, 99), t0);
  m = ledger.Grant(Limited(10, 200), t0);
  EXPECT_EQ(Find(m, 4)->processed_steps(), 256u);
  // Another incarnation of actor 4 (the process restarted) counts from its own start.
  ledger.Processed(Chunk(4, 0, 0, 8, 100), t0);
  m = ledger.Grant(Limited(10, 200), t0);
  EXPECT_EQ(Find(m, 4)->processed_steps(), 8u);
}

TEST(CreditLedgerTest, GrantsCarryEachActorsSequenceHorizons) {
  CreditLedger ledger;
  const auto t0 = Clock::now();
  ledger.Processed(Chunk(1, 0, 0, 10, 7), t0);
  const std::vector<StreamHorizon> horizons = {
      {.actor_id = 1, .incarnation = 7, .received = 5, .after_gap = 9, .durable = 3},
      // An older incarnation of actor 2 the ledger does not know: not listed.
      {.actor_id = 2, .incarnation = 6, .received = 1, .after_gap = 0, .durable = 1}};
  InsertCredit m = ledger.Grant(Limited(10, 200), t0, 0, horizons);
  ASSERT_NE(Find(m, 1), nullptr);
  EXPECT_EQ(Find(m, 1)->incarnation(), 7u);
  EXPECT_EQ(Find(m, 1)->received_sequence(), 5u);
  EXPECT_EQ(Find(m, 1)->received_after_gap(), 9u);
  EXPECT_EQ(Find(m, 1)->durable_sequence(), 3u);
  EXPECT_EQ(Find(m, 2), nullptr);
  // Without pacing the horizons are still sent, for every stream.
  m = ledger.Grant(ReplayTable::Credit{}, t0, 0, horizons);
  EXPECT_TRUE(m.unlimited());
  ASSERT_EQ(m.actors_size(), 2);
  EXPECT_EQ(Find(m, 2)->durable_sequence(), 1u);
}

TEST(CreditLedgerTest, RemembersAtMostMaxActorsDroppingTheLongestIdle) {
  CreditLedger ledger(CreditLedgerConfig{.max_actors = 2});
  const auto t0 = Clock::now();
  ledger.Processed(Chunk(1, 0, 0, 1), t0);
  ledger.Processed(Chunk(2, 0, 0, 1), t0 + milliseconds(1));
  ledger.Processed(Chunk(3, 0, 0, 1), t0 + milliseconds(2));
  const InsertCredit m = ledger.Grant(Limited(10, 200), t0 + milliseconds(3));
  EXPECT_EQ(m.actors_size(), 2);
  EXPECT_EQ(Find(m, 1), nullptr);
  EXPECT_NE(Find(m, 3), nullptr);
}

}  // namespace
}  // namespace col::replay
