#include "replay/duplicate_filter.h"

#include <gtest/gtest.h>

#include "tests/replay/test_util.h"

namespace col::replay {
namespace {

TransitionChunk Chunk(uint32_t actor, uint64_t incarnation, uint64_t episode, uint32_t first_step,
                      uint32_t steps) {
  TransitionChunk c = testing::IndexedChunk(steps, 0, actor);
  c.set_incarnation(incarnation);
  c.set_episode_id(episode);
  c.set_first_step(first_step);
  return c;
}

// Accepts the chunk when Check passes; returns whether it did.
bool Offer(DuplicateFilter* f, const TransitionChunk& c) {
  if (!f->Check(c).ok()) return false;
  f->Accept(c);
  return true;
}

TEST(DuplicateFilterTest, RejectsRepeatedStepsOfAnEpisodeAndNothingElse) {
  DuplicateFilter f;
  EXPECT_TRUE(Offer(&f, Chunk(3, 77, 5, 0, 64)));
  EXPECT_TRUE(Offer(&f, Chunk(3, 77, 5, 64, 64)));
  const Status st = f.Check(Chunk(3, 77, 5, 64, 64));  // the same chunk again
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(
      st.message().find("episode 5 steps 64..127 repeat steps already accepted (0 up to 127)"),
      std::string::npos)
      << st.message();
  EXPECT_FALSE(Offer(&f, Chunk(3, 77, 5, 0, 64)));    // an older one
  EXPECT_FALSE(Offer(&f, Chunk(3, 77, 5, 100, 64)));  // overlapping
  EXPECT_TRUE(Offer(&f, Chunk(3, 77, 5, 200, 10)));   // after a lost chunk: a gap, not a repeat
  EXPECT_TRUE(Offer(&f, Chunk(3, 77, 6, 0, 64)));     // another episode
  EXPECT_TRUE(Offer(&f, Chunk(4, 77, 5, 0, 64)));     // another actor
  EXPECT_EQ(f.streams(), 2);
  EXPECT_EQ(f.episodes(), 3);
}

// A chunk lost on the way and sent again after later chunks of its episode (to a
// restarted replay, or after a stall) is new data; a second copy of it is not.
TEST(DuplicateFilterTest, AChunkArrivingAfterLaterOnesOfItsEpisodeIsNewData) {
  DuplicateFilter f;
  EXPECT_TRUE(Offer(&f, Chunk(3, 77, 5, 0, 64)));
  EXPECT_TRUE(Offer(&f, Chunk(3, 77, 5, 128, 64)));  // 64..127 lost on the way
  EXPECT_TRUE(Offer(&f, Chunk(3, 77, 5, 64, 64)));   // sent again: fills the gap
  EXPECT_FALSE(Offer(&f, Chunk(3, 77, 5, 64, 64)));
  EXPECT_FALSE(Offer(&f, Chunk(3, 77, 5, 100, 64)));
  EXPECT_TRUE(Offer(&f, Chunk(3, 77, 5, 192, 8)));
  // The ranges survive a checkpoint.
  EXPECT_TRUE(Offer(&f, Chunk(3, 77, 6, 32, 32)));  // 0..31 still missing
  google::protobuf::RepeatedPtrField<ChunkStreamState> state;
  f.Save(&state);
  DuplicateFilter g;
  g.Restore(state);
  EXPECT_FALSE(Offer(&g, Chunk(3, 77, 6, 32, 32)));
  EXPECT_TRUE(Offer(&g, Chunk(3, 77, 6, 0, 32)));
  EXPECT_FALSE(Offer(&g, Chunk(3, 77, 5, 0, 200)));
  // A checkpoint written before ranges existed: steps [0, next_step) were accepted.
  ChunkStreamState old;
  old.set_actor_id(1);
  old.set_incarnation(2);
  old.add_episode_id(0);
  old.add_next_step(64);
  state.Clear();
  *state.Add() = old;
  g.Restore(state);
  EXPECT_FALSE(Offer(&g, Chunk(1, 2, 0, 0, 64)));
  EXPECT_TRUE(Offer(&g, Chunk(1, 2, 0, 64, 64)));
}

TEST(DuplicateFilterTest, ARestartedActorWithANewIncarnationIsNewData) {
  DuplicateFilter f;
  // Before the crash: episodes 0 and 1 of actor 2.
  EXPECT_TRUE(Offer(&f, Chunk(2, 1111, 0, 0, 64)));
  EXPECT_TRUE(Offer(&f, Chunk(2, 1111, 1, 0, 30)));
  // Restarted (col-launch keeps the actor id): episode ids and steps start at 0 again.
  EXPECT_TRUE(Offer(&f, Chunk(2, 2222, 0, 0, 64)));
  EXPECT_TRUE(Offer(&f, Chunk(2, 2222, 1, 0, 30)));
  // A retransmit of the old incarnation is still recognised.
  EXPECT_FALSE(Offer(&f, Chunk(2, 1111, 0, 0, 64)));
  // Without an incarnation a restart would look like a retransmit: that is why it exists.
  EXPECT_TRUE(Offer(&f, Chunk(9, 0, 0, 0, 64)));
  EXPECT_FALSE(Offer(&f, Chunk(9, 0, 0, 0, 64)));
}

TEST(DuplicateFilterTest, MemoryIsBoundedLeastRecentlyUsedFirst) {
  DuplicateFilter f({.episodes_per_stream = 4, .max_streams = 3});
  for (uint64_t e = 0; e < 4; ++e) ASSERT_TRUE(Offer(&f, Chunk(1, 1, e, 0, 8)));
  ASSERT_TRUE(Offer(&f, Chunk(1, 1, 0, 8, 8)));  // episode 0 is used again: 1 is now the oldest
  ASSERT_TRUE(Offer(&f, Chunk(1, 1, 4, 0, 8)));  // forgets episode 1
  EXPECT_EQ(f.episodes(), 4);
  EXPECT_FALSE(Offer(&f, Chunk(1, 1, 0, 0, 8)));
  EXPECT_FALSE(Offer(&f, Chunk(1, 1, 2, 0, 8)));
  EXPECT_TRUE(Offer(&f, Chunk(1, 1, 1, 0, 8)));  // forgotten: accepted again (documented)
  for (uint32_t a = 2; a <= 4; ++a) ASSERT_TRUE(Offer(&f, Chunk(a, 1, 0, 0, 8)));
  EXPECT_EQ(f.streams(), 3);  // actor 1, the least recently used, was forgotten
  EXPECT_TRUE(Offer(&f, Chunk(1, 1, 2, 0, 8)));
  EXPECT_EQ(f.streams(), 3);
}

TEST(DuplicateFilterTest, SaveRestoreKeepsWhatWasAccepted) {
  DuplicateFilter f;
  ASSERT_TRUE(Offer(&f, Chunk(1, 5, 0, 0, 16)));
  ASSERT_TRUE(Offer(&f, Chunk(2, 6, 3, 0, 16)));
  ASSERT_TRUE(Offer(&f, Chunk(1, 5, 1, 0, 16)));
  google::protobuf::RepeatedPtrField<ChunkStreamState> state;
  f.Save(&state);
  ASSERT_EQ(state.size(), 2);
  EXPECT_EQ(state.Get(0).actor_id(), 2u);  // least recently used first
  EXPECT_EQ(state.Get(1).episode_id_size(), 2);

  DuplicateFilter g;
  g.Restore(state);
  EXPECT_FALSE(Offer(&g, Chunk(1, 5, 0, 0, 16)));
  EXPECT_FALSE(Offer(&g, Chunk(2, 6, 3, 8, 16)));
  EXPECT_TRUE(Offer(&g, Chunk(1, 5, 1, 16, 16)));
  google::protobuf::RepeatedPtrField<ChunkStreamState> again;
  g.Save(&again);
  EXPECT_EQ(again.Get(1).next_step(1), 32u);

  // A smaller filter keeps the most recently used part.
  DuplicateFilter small({.episodes_per_stream = 1, .max_streams = 1});
  small.Restore(state);
  EXPECT_EQ(small.streams(), 1);
  EXPECT_EQ(small.episodes(), 1);
  EXPECT_FALSE(Offer(&small, Chunk(1, 5, 1, 0, 16)));
}

}  // namespace
}  // namespace col::replay
