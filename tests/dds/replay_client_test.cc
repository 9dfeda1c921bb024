// DdsReplayClient over a real DDS domain (loopback): a reopened col/transitions
// writer is a new writer to the replay's reader, and chunks keep arriving
// through it (the actor's way out of a writer whose chunks stopped arriving).
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>
#include <vector>

#include "idl/dds/dds_replay_client.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "tests/dds/domain_lease.h"

namespace col::dds {
namespace {

using std::chrono::milliseconds;

TransitionChunk Chunk(uint64_t sequence) {
  TransitionChunk c;
  c.set_actor_id(3);
  c.set_sequence(sequence);
  return c;
}

TEST(DdsReplayClientTest, AReopenedInsertWriterIsANewWriterAndDelivers) {
  ParticipantConfig pc;
  pc.profile = "local-udp";
  pc.domain_id = testing::LeaseDomainId();
  pc.name = "replay-client-test";
  auto participant = Participant::Create(pc);
  ASSERT_TRUE(participant.ok()) << participant.status().ToString();
  auto reader = Reader<TransitionChunk>::Create(**participant, kTransitions);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  auto client = DdsReplayClient::Create(**participant, {.insert = true});
  ASSERT_TRUE(client.ok()) << client.status().ToString();
  ASSERT_TRUE((*client)->WaitForInsertReaders(milliseconds(5000)).ok());
  ASSERT_TRUE(reader->WaitForWriters(1, milliseconds(5000)).ok());
  EXPECT_EQ((*client)->insert_readers(), 1);
  const std::vector<WriterId> before = reader->matched_writer_ids();
  ASSERT_EQ(before.size(), 1u);

  ASSERT_TRUE((*client)->Insert(Chunk(0)).ok());
  ASSERT_TRUE((*client)->ReopenInsertWriter().ok());
  ASSERT_TRUE((*client)->WaitForInsertReaders(milliseconds(5000)).ok());
  ASSERT_TRUE((*client)->Insert(Chunk(1)).ok());
  ASSERT_TRUE((*client)->WaitForAcknowledgments(milliseconds(5000)).ok());

  // The reader sees another writer, and only that one, once the old one is gone.
  const auto until = std::chrono::steady_clock::now() + milliseconds(5000);
  std::vector<WriterId> after;
  while (std::chrono::steady_clock::now() < until) {
    after = reader->matched_writer_ids();
    if (after.size() == 1 && !(after[0] == before[0])) break;
    std::this_thread::sleep_for(milliseconds(20));
  }
  ASSERT_EQ(after.size(), 1u);
  EXPECT_FALSE(after[0] == before[0]) << "the reopened writer has a GUID of its own";

  std::set<uint64_t> got;
  while (got.size() < 2 && std::chrono::steady_clock::now() < until + milliseconds(5000)) {
    auto taken = reader->WaitTake(milliseconds(200));
    ASSERT_TRUE(taken.ok()) << taken.status().ToString();
    for (const TransitionChunk& c : *taken) got.insert(c.sequence());
  }
  EXPECT_TRUE(got.count(1)) << "the chunk written through the new writer arrived";
}

}  // namespace
}  // namespace col::dds
