#include "replay/sequence_horizons.h"

#include <gtest/gtest.h>

namespace col::replay {
namespace {

const StreamHorizon* Of(const std::vector<StreamHorizon>& hs, uint32_t actor) {
  for (const StreamHorizon& h : hs) {
    if (h.actor_id == actor) return &h;
  }
  return nullptr;
}

TEST(SequenceHorizonsTest, TheHorizonIsContiguousAndAGapIsReportedAndCounted) {
  SequenceHorizons h;
  EXPECT_EQ(h.Taken(1, 9, 0), 0u);
  EXPECT_EQ(h.Taken(1, 9, 1), 0u);
  EXPECT_EQ(h.Taken(1, 9, 4), 2u);  // 2 and 3 missing
  EXPECT_EQ(h.Taken(1, 9, 5), 0u);
  auto n = h.Newest();
  ASSERT_NE(Of(n, 1), nullptr);
  EXPECT_EQ(Of(n, 1)->received, 2u);
  EXPECT_EQ(Of(n, 1)->after_gap, 4u);
  // The missing ones arrive (sent again): the horizon jumps past everything taken.
  EXPECT_EQ(h.Taken(1, 9, 3), 0u);
  EXPECT_EQ(h.Taken(1, 9, 2), 0u);
  n = h.Newest();
  EXPECT_EQ(Of(n, 1)->received, 6u);
  EXPECT_EQ(Of(n, 1)->after_gap, 0u);
  EXPECT_EQ(h.Taken(1, 9, 2), 0u) << "a repeat changes nothing";
  EXPECT_EQ(h.Newest()[0].received, 6u);
}

TEST(SequenceHorizonsTest, DurableIsWhatACheckpointHeldAndARestoreStartsThere) {
  SequenceHorizons h;
  for (uint64_t s = 0; s < 3; ++s) h.Taken(2, 5, s);
  google::protobuf::RepeatedPtrField<ChunkStreamHorizon> saved;
  h.Save(&saved);
  for (uint64_t s = 3; s < 6; ++s) h.Taken(2, 5, s);
  EXPECT_EQ(h.Newest()[0].durable, 0u) << "not durable until the file is written";
  h.MarkDurable(saved);
  EXPECT_EQ(h.Newest()[0].durable, 3u);
  EXPECT_EQ(h.Newest()[0].received, 6u);
  // A replay restored from that checkpoint has 0..2: received and durable are 3.
  SequenceHorizons restored;
  restored.Restore(saved);
  ASSERT_EQ(restored.Newest().size(), 1u);
  EXPECT_EQ(restored.Newest()[0].received, 3u);
  EXPECT_EQ(restored.Newest()[0].durable, 3u);
  EXPECT_EQ(restored.Taken(2, 5, 3), 0u) << "sent again from the horizon: no gap";
}

TEST(SequenceHorizonsTest, TheNewestIncarnationOfAnActorIsReportedAndMemoryIsBounded) {
  SequenceHorizons h({.max_streams = 2, .max_above = 3});
  h.Taken(1, 100, 0);
  h.Taken(1, 200, 0);  // actor 1 restarted
  h.Taken(1, 200, 1);
  ASSERT_EQ(h.Newest().size(), 1u);
  EXPECT_EQ(h.Newest()[0].incarnation, 200u);
  EXPECT_EQ(h.Newest()[0].received, 2u);
  h.Taken(2, 1, 0);  // a third stream: the least recently used (1/100) goes
  EXPECT_EQ(h.streams(), 2);
  // More than max_above taken above a gap: the gap is given up as lost.
  for (uint64_t s = 10; s < 14; ++s) h.Taken(2, 1, s);
  EXPECT_EQ(h.given_up(), 9u);  // 1..9
  EXPECT_EQ(Of(h.Newest(), 2)->received, 14u);
}

}  // namespace
}  // namespace col::replay
