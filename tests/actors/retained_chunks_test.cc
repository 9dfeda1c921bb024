#include "actors/retained_chunks.h"

#include <gtest/gtest.h>

#include <vector>

namespace col::actors {
namespace {

using Clock = RetainedChunks::Clock;
using std::chrono::milliseconds;

TransitionChunk Chunk(uint64_t sequence, uint32_t steps = 4) {
  TransitionChunk c;
  c.set_actor_id(3);
  c.set_sequence(sequence);
  c.set_num_steps(steps);
  for (uint32_t i = 0; i < steps; ++i) {
    c.add_obs(1.0f);
    c.add_next_obs(1.0f);
    c.add_action(0.0f);
    c.add_reward(0.0f);
    c.add_terminal(false);
    c.add_truncated(false);
  }
  return c;
}

// The replay's credit from `replay` with this actor's horizons.
InsertCredit Credit(uint64_t replay, uint64_t received, uint64_t after_gap, uint64_t durable) {
  InsertCredit m;
  m.set_replay_incarnation(replay);
  ActorCredit* a = m.add_actors();
  a->set_actor_id(3);
  a->set_received_sequence(received);
  a->set_received_after_gap(after_gap);
  a->set_durable_sequence(durable);
  return m;
}

std::vector<uint64_t> Sequences(const std::vector<const TransitionChunk*>& chunks) {
  std::vector<uint64_t> out;
  for (const TransitionChunk* c : chunks) out.push_back(c->sequence());
  return out;
}

TEST(RetainedChunksTest, ForgetsWhatIsDurableAndSendsTheRestToARestartedReplay) {
  RetainedChunks r({.max_bytes = 1 << 20, .resend_after = milliseconds(5000)});
  const auto t0 = Clock::now();
  for (uint64_t s = 0; s < 6; ++s) r.Sent(Chunk(s), t0);
  // Replay 11 took all six; its checkpoint holds the first two.
  InsertCredit m = Credit(11, 6, 0, 2);
  EXPECT_TRUE(r.Update(m, &m.actors(0), t0).empty());
  EXPECT_EQ(r.size(), 4u);
  // Replay 12 (restarted from that checkpoint) has sequences 0 and 1: 2..5 go again, in order.
  m = Credit(12, 2, 0, 2);
  EXPECT_EQ(Sequences(r.Update(m, &m.actors(0), t0 + milliseconds(10))),
            (std::vector<uint64_t>{2, 3, 4, 5}));
  EXPECT_EQ(r.replay_restarts(), 1u);
  EXPECT_EQ(r.resent(), 4u);
  // The same credit again: nothing more to do.
  EXPECT_TRUE(r.Update(m, &m.actors(0), t0 + milliseconds(20)).empty());
  // A new replay that has nothing of this actor (no checkpoint): everything kept goes.
  m = Credit(13, 0, 0, 0);
  EXPECT_EQ(Sequences(r.Update(m, nullptr, t0 + milliseconds(30))),
            (std::vector<uint64_t>{2, 3, 4, 5}));
}

TEST(RetainedChunksTest, ResendsAGapOfLostChunksOnlyOnceItIsOldEnough) {
  RetainedChunks r({.max_bytes = 1 << 20, .resend_after = milliseconds(1000)});
  const auto t0 = Clock::now();
  for (uint64_t s = 0; s < 8; ++s) r.Sent(Chunk(s), t0);
  // Sequences 3 and 4 never arrived; 5.. did.
  InsertCredit m = Credit(11, 3, 5, 0);
  EXPECT_TRUE(r.Update(m, &m.actors(0), t0 + milliseconds(500)).empty()) << "maybe in flight";
  EXPECT_EQ(Sequences(r.Update(m, &m.actors(0), t0 + milliseconds(1000))),
            (std::vector<uint64_t>{3, 4}));
  EXPECT_FALSE(r.lost_again()) << "a first loss";
  // Sent again just now: not again until resend_after has passed once more.
  EXPECT_TRUE(r.Update(m, &m.actors(0), t0 + milliseconds(1500)).empty());
  EXPECT_FALSE(r.lost_again());
  EXPECT_EQ(r.Update(m, &m.actors(0), t0 + milliseconds(2000)).size(), 2u);
  EXPECT_TRUE(r.lost_again()) << "the copies went missing too";
  // Nothing missing: chunks in flight are not sent again, however old.
  m = Credit(11, 8, 0, 0);
  EXPECT_TRUE(r.Update(m, &m.actors(0), t0 + milliseconds(9000)).empty());
  // Chunks the replay has not received, without a gap, for longer than resend_after
  // (a stall): sent again.
  r.Sent(Chunk(8), t0 + milliseconds(9000));
  EXPECT_EQ(Sequences(r.Update(m, &m.actors(0), t0 + milliseconds(10000))),
            (std::vector<uint64_t>{8}));
  EXPECT_FALSE(r.lost_again()) << "8 was sent once before";
}

TEST(RetainedChunksTest, TheBoundDropsTheOldestAndCountsThem) {
  const uint64_t one = RetainedChunks::Bytes(Chunk(0));
  RetainedChunks r({.max_bytes = 3 * one, .resend_after = milliseconds(1000)});
  const auto t0 = Clock::now();
  for (uint64_t s = 0; s < 5; ++s) r.Sent(Chunk(s), t0);
  EXPECT_EQ(r.size(), 3u);
  EXPECT_EQ(r.bytes(), 3 * one);
  EXPECT_EQ(r.dropped_chunks(), 2u);
  EXPECT_EQ(r.dropped_steps(), 8u);
  InsertCredit m = Credit(11, 0, 0, 0);
  ASSERT_TRUE(r.Update(m, &m.actors(0), t0).empty());
  m = Credit(12, 0, 0, 0);
  EXPECT_EQ(Sequences(r.Update(m, &m.actors(0), t0)), (std::vector<uint64_t>{2, 3, 4}));
}

}  // namespace
}  // namespace col::actors
