// The real DDS path between separate processes: this test receives what
// dds_peer processes send over the topics of idl/dds/topics.h. Each test uses
// its own random domain, and ends its peers (by PID) and cleans the shared
// memory they leave. Timeouts are generous; nothing is timed.
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/transitions.pb.h"
#include "idl/proto/weights.pb.h"
#include "tests/dds/peer_process.h"
#include "tests/dds/test_messages.h"

namespace col::dds::testing {
namespace {

using google::protobuf::util::MessageDifferencer;
using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr milliseconds kMatchTimeout{30000};
constexpr auto kTestDeadline = seconds(180);

class TransportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.domain_id = LeaseDomainId();
    config_.name = "dds_transport_test";
  }
  void TearDown() override {
    peers_.clear();  // kills and reaps any peer still running
    CleanSharedMemory();
  }

  PeerProcess* StartPeer(std::vector<std::string> args) {
    args.insert(args.begin(), COL_DDS_PEER_PATH);
    args.push_back("--dds-domain");
    args.push_back(std::to_string(config_.domain_id));
    args.push_back("--dds-profile");
    args.push_back(config_.profile);
    auto peer = PeerProcess::Start(args);
    EXPECT_NE(peer, nullptr) << "could not start " << COL_DDS_PEER_PATH;
    peers_.push_back(std::move(peer));
    return peers_.back().get();
  }

  ParticipantConfig config_;
  std::vector<std::unique_ptr<PeerProcess>> peers_;
};

// Two writers x 10,000 LunarLander chunks: none lost, duplicated or reordered
// per writer, every byte as sent; then each writer's 1 MiB snapshot intact.
void ExchangeChunksAndWeights(const ParticipantConfig& config,
                              const std::function<PeerProcess*(std::vector<std::string>)>& start) {
  constexpr uint64_t kChunks = 10000;
  constexpr size_t kWeightBytes = 1u << 20;
  const std::vector<uint32_t> actors = {1, 2};

  auto participant = Participant::Create(config);
  ASSERT_TRUE(participant.ok()) << participant.status().ToString();
  auto chunks = Reader<TransitionChunk>::Create(**participant, kTransitions);
  ASSERT_TRUE(chunks.ok()) << chunks.status().ToString();
  auto weights = Reader<WeightSnapshot>::Create(**participant, kWeights);
  ASSERT_TRUE(weights.ok()) << weights.status().ToString();

  std::vector<PeerProcess*> senders;
  for (uint32_t a : actors) {
    // Only actor 1 publishes a snapshot: the weights topic keeps the newest one.
    senders.push_back(
        start({"chunks", "--actor-id", std::to_string(a), "--count", std::to_string(kChunks),
               "--weights-bytes", std::to_string(a == 1 ? kWeightBytes : 0)}));
    ASSERT_NE(senders.back(), nullptr);
  }

  std::map<uint32_t, uint64_t> next_seq;
  uint64_t received = 0;
  uint64_t content_mismatches = 0;
  const auto deadline = std::chrono::steady_clock::now() + kTestDeadline;
  while (received < kChunks * actors.size() && std::chrono::steady_clock::now() < deadline) {
    auto batch = chunks->WaitTake(milliseconds(200));
    ASSERT_TRUE(batch.ok()) << batch.status().ToString();
    for (const TransitionChunk& c : *batch) {
      ASSERT_TRUE(c.actor_id() == 1 || c.actor_id() == 2) << "unknown actor " << c.actor_id();
      // In order, no gap, no duplicate, per writer.
      ASSERT_EQ(c.sequence(), next_seq[c.actor_id()]) << "actor " << c.actor_id();
      ++next_seq[c.actor_id()];
      if (!MessageDifferencer::Equals(c, MakeChunk(c.actor_id(), c.sequence()))) {
        ++content_mismatches;
      }
      ++received;
    }
  }
  EXPECT_EQ(received, kChunks * actors.size());
  for (uint32_t a : actors) EXPECT_EQ(next_seq[a], kChunks) << "actor " << a;
  EXPECT_EQ(content_mismatches, 0u);
  EXPECT_EQ(chunks->rejected().total(), 0u);

  std::map<uint64_t, bool> snapshot_ok;
  while (snapshot_ok.empty() && std::chrono::steady_clock::now() < deadline) {
    auto batch = weights->WaitTake(milliseconds(200));
    ASSERT_TRUE(batch.ok()) << batch.status().ToString();
    for (const WeightSnapshot& w : *batch) {
      snapshot_ok[w.version()] =
          MessageDifferencer::Equals(w, MakeWeights(kWeightBytes, w.version()));
    }
  }
  ASSERT_EQ(snapshot_ok.size(), 1u);
  EXPECT_TRUE(snapshot_ok[1]) << "the 1 MiB snapshot differs from what actor 1 sent";

  for (PeerProcess* p : senders) {
    EXPECT_EQ(p->Wait(milliseconds(60000)), 0) << p->pending_output();
  }
}

TEST_F(TransportTest, TwoProcessesExchangeChunksAndWeightsOverShm) {
  ExchangeChunksAndWeights(config_,
                           [this](std::vector<std::string> a) { return StartPeer(std::move(a)); });
}

TEST_F(TransportTest, TwoProcessesExchangeChunksAndWeightsOverUdp) {
  config_.profile = "local-udp";
  ExchangeChunksAndWeights(config_,
                           [this](std::vector<std::string> a) { return StartPeer(std::move(a)); });
}

TEST_F(TransportTest, BadPayloadsAreRejectedByReasonAndGoodOnesKeepFlowing) {
  constexpr uint64_t kRounds = 3;
  constexpr uint64_t kTail = 100;
  constexpr uint64_t kGood = kRounds * 4 + kTail;
  auto participant = Participant::Create(config_);
  ASSERT_TRUE(participant.ok()) << participant.status().ToString();
  auto chunks = Reader<TransitionChunk>::Create(**participant, kTransitions);
  ASSERT_TRUE(chunks.ok()) << chunks.status().ToString();

  PeerProcess* peer = StartPeer({"bad", "--actor-id", "5", "--rounds", std::to_string(kRounds)});
  ASSERT_NE(peer, nullptr);

  uint64_t next = 0;
  const auto deadline = std::chrono::steady_clock::now() + kTestDeadline;
  while (next < kGood && std::chrono::steady_clock::now() < deadline) {
    auto batch = chunks->WaitTake(milliseconds(200));
    ASSERT_TRUE(batch.ok()) << batch.status().ToString();
    for (const TransitionChunk& c : *batch) {
      ASSERT_EQ(c.sequence(), next);
      EXPECT_TRUE(MessageDifferencer::Equals(c, MakeChunk(5, next)));
      ++next;
    }
  }
  EXPECT_EQ(next, kGood);
  const RejectCounts rejected = chunks->rejected();
  EXPECT_EQ(rejected[RejectReason::kTruncated], kRounds);
  EXPECT_EQ(rejected[RejectReason::kWrongType], kRounds);
  EXPECT_EQ(rejected[RejectReason::kOversized], kRounds);
  EXPECT_EQ(rejected[RejectReason::kMalformed], kRounds);
  EXPECT_EQ(rejected.total(), 4 * kRounds);
  EXPECT_EQ(chunks->taken(), kGood);
  EXPECT_EQ(peer->Wait(milliseconds(60000)), 0) << peer->pending_output();
}

TEST_F(TransportTest, LateJoiningReaderGetsTheLastWeightSnapshot) {
  PeerProcess* peer = StartPeer({"weights", "--versions", "3", "--weights-bytes", "153600"});
  ASSERT_NE(peer, nullptr);
  auto line = peer->ReadLine(kMatchTimeout);
  ASSERT_TRUE(line.has_value()) << "peer did not publish";
  EXPECT_EQ(*line, "published 3");

  // Join only now, after every snapshot was written.
  auto participant = Participant::Create(config_);
  ASSERT_TRUE(participant.ok()) << participant.status().ToString();
  auto weights = Reader<WeightSnapshot>::Create(**participant, kWeights);
  ASSERT_TRUE(weights.ok()) << weights.status().ToString();
  ASSERT_TRUE(weights->WaitForWriters(1, kMatchTimeout).ok());
  auto batch = weights->WaitTake(kMatchTimeout);
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  ASSERT_EQ(batch->size(), 1u);
  EXPECT_EQ((*batch)[0].version(), 3u);
  EXPECT_TRUE(MessageDifferencer::Equals((*batch)[0], MakeWeights(153600, 3)));

  peer->CloseStdin();
  EXPECT_EQ(peer->Wait(milliseconds(30000)), 0);
}

TEST_F(TransportTest, WriterRefusesMessagesOverTheTopicLimit) {
  auto participant = Participant::Create(config_);
  ASSERT_TRUE(participant.ok()) << participant.status().ToString();
  auto writer = Writer<TransitionChunk>::Create(**participant, kTransitions);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  TransitionChunk big = MakeChunk(1, 0);
  big.mutable_obs()->Resize(static_cast<int>(kTransitions.spec.qos.max_payload_bytes / 4 + 1), 0.f);
  Status s = writer->Write(big);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.message().find("col/transitions"), std::string::npos) << s.message();
  EXPECT_EQ(writer->written(), 0u);
}

// Inodes of the sockets this process holds (from /proc/self/fd).
std::set<std::string> OwnSocketInodes() {
  std::set<std::string> out;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const std::string target = std::filesystem::read_symlink(entry.path(), ec).string();
    if (!ec && target.starts_with("socket:[")) out.insert(target.substr(8, target.size() - 9));
  }
  return out;
}

// The local addresses (hex "0100007F:1F90") of this process's UDP sockets, from /proc/net/udp.
std::vector<std::string> OwnUdpLocalAddresses() {
  const auto inodes = OwnSocketInodes();
  std::vector<std::string> out;
  std::ifstream in("/proc/net/udp");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string x; fields >> x;) f.push_back(x);
    if (f.size() > 9 && inodes.count(f[9]) != 0) out.push_back(f[1]);
  }
  return out;
}

TEST_F(TransportTest, EveryUdpSocketIsBoundToLoopback) {
  for (const std::string profile : {"local", "local-udp"}) {
    SCOPED_TRACE(profile);
    config_.profile = profile;
    auto participant = Participant::Create(config_);
    ASSERT_TRUE(participant.ok()) << participant.status().ToString();
    auto writer = Writer<WeightSnapshot>::Create(**participant, kWeights);
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
    auto reader = Reader<WeightSnapshot>::Create(**participant, kWeights);
    ASSERT_TRUE(reader.ok()) << reader.status().ToString();
    const auto addresses = OwnUdpLocalAddresses();
    EXPECT_FALSE(addresses.empty()) << "found no UDP sockets of this process";
    for (const std::string& a : addresses) {
      // 127.0.0.1 in /proc/net/udp's little-endian hex; 0.0.0.0 would mean every
      // interface (and a multicast listener), which the profiles must not open.
      EXPECT_TRUE(a.starts_with("0100007F:")) << "UDP socket bound to " << a;
    }
  }
}

TEST(ParticipantConfigTest, BadDomainAndMissingFilesAreClearErrors) {
  ParticipantConfig c;
  c.domain_id = 500;
  auto d = ResolveDomainId(c);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(d.status().message().find("500"), std::string::npos);

  c.profile_file = "/nonexistent/col.xml";
  auto f = ResolveProfileFile(c);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kNotFound);
  EXPECT_NE(f.status().message().find("/nonexistent/col.xml"), std::string::npos);

  ParticipantConfig good;
  good.domain_id = LeaseDomainId();
  good.profile = "no-such-profile";
  auto p = Participant::Create(good);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kNotFound);
  EXPECT_NE(p.status().message().find("no-such-profile"), std::string::npos);
}

TEST(ParticipantConfigTest, DomainComesFromEnvironmentWhenNotConfigured) {
  ParticipantConfig c;
  ASSERT_EQ(setenv("COL_DDS_DOMAIN", "17", 1), 0);
  auto d = ResolveDomainId(c);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(*d, 17);
  c.domain_id = 3;
  EXPECT_EQ(*ResolveDomainId(c), 3);
  ASSERT_EQ(setenv("COL_DDS_DOMAIN", "x1", 1), 0);
  c.domain_id = -1;
  EXPECT_EQ(ResolveDomainId(c).status().code(), StatusCode::kInvalidArgument);
  unsetenv("COL_DDS_DOMAIN");
  EXPECT_EQ(*ResolveDomainId(c), 0);
}

}  // namespace
}  // namespace col::dds::testing
