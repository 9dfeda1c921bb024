// dds_peer: the other process of the DDS transport tests. One run plays one
// role against a test in another process:
//   chunks   write --count TransitionChunks as actor --actor-id, then one
//            --weights-bytes WeightSnapshot, wait for acknowledgments, exit
//   bad      interleave forged payloads (truncated, wrong type, oversized,
//            malformed) with good chunks, wait for acknowledgments, exit
//   weights  publish snapshots 1..--versions, print "published N", and keep
//            serving them to late joiners until stdin closes
// Exit code 0 on success; errors go to stderr.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include "idl/base/log.h"
#include "idl/dds/flags.h"
#include "idl/dds/participant.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/transitions.pb.h"
#include "idl/proto/weights.pb.h"
#include "tests/dds/test_messages.h"

namespace col::dds::testing {
namespace {

using std::chrono::milliseconds;
constexpr milliseconds kMatchTimeout{30000};
constexpr milliseconds kAckTimeout{60000};

struct PeerConfig {
  std::string mode;  // chunks | bad | weights
  ParticipantConfig participant;
  uint32_t actor_id = 1;            // actor id stamped on chunks
  uint64_t count = 10000;           // chunks to write (mode chunks)
  size_t weights_bytes = 1u << 20;  // snapshot size (0: mode chunks sends none)
  uint64_t versions = 3;            // snapshots to publish (mode weights)
  uint64_t rounds = 3;              // forged payloads per kind (mode bad)
  uint64_t tail = 100;              // good chunks after the forged ones (mode bad)
};

Status RunChunks(Participant& p, const PeerConfig& c) {
  COL_ASSIGN_OR_RETURN(auto chunks, Writer<TransitionChunk>::Create(p, kTransitions));
  COL_ASSIGN_OR_RETURN(auto weights, Writer<WeightSnapshot>::Create(p, kWeights));
  COL_RETURN_IF_ERROR(chunks.WaitForReaders(1, kMatchTimeout));
  for (uint64_t seq = 0; seq < c.count; ++seq) {
    COL_RETURN_IF_ERROR(chunks.Write(MakeChunk(c.actor_id, seq)));
  }
  COL_RETURN_IF_ERROR(chunks.WaitForAcknowledgments(kAckTimeout));
  if (c.weights_bytes > 0) {
    COL_RETURN_IF_ERROR(weights.WaitForReaders(1, kMatchTimeout));
    COL_RETURN_IF_ERROR(weights.Write(MakeWeights(c.weights_bytes, c.actor_id)));
    COL_RETURN_IF_ERROR(weights.WaitForAcknowledgments(kAckTimeout));
  }
  std::printf("written %llu timeout_retries %llu\n",
              static_cast<unsigned long long>(chunks.written()),
              static_cast<unsigned long long>(chunks.timeout_retries()));
  return Status::Ok();
}

Status RunBad(Participant& p, const PeerConfig& c) {
  COL_ASSIGN_OR_RETURN(
      auto raw, WriterCore::Create(p, kTransitions.spec, TransitionChunk::default_instance(), {}));
  COL_RETURN_IF_ERROR(raw->WaitForReaders(1, kMatchTimeout));
  uint64_t seq = 0;
  auto good = [&]() { return raw->Write(MakeChunk(c.actor_id, seq++)); };
  const std::string full = MakeChunk(c.actor_id, 999999).SerializeAsString();
  // A message from another topic. (Some foreign messages do not even parse as a
  // TransitionChunk and count as malformed; this one parses with unknown fields.)
  WeightSnapshot weights;
  weights.set_version(4);
  weights.set_architecture("mlp 8-64-2");
  weights.add_tensors()->add_data(0.25f);
  const std::string foreign = weights.SerializeAsString();
  TransitionChunk big = MakeChunk(c.actor_id, 0);
  big.mutable_obs()->Resize(static_cast<int>(kTransitions.spec.qos.max_payload_bytes / 4 + 1024),
                            0.5f);
  const std::string oversized = big.SerializeAsString();
  const std::string garbage(300, '\xff');
  for (uint64_t r = 0; r < c.rounds; ++r) {
    COL_RETURN_IF_ERROR(good());
    COL_RETURN_IF_ERROR(
        raw->WriteRaw(full.substr(0, full.size() / 2), static_cast<uint32_t>(full.size())));
    COL_RETURN_IF_ERROR(good());
    COL_RETURN_IF_ERROR(raw->WriteRaw(foreign, static_cast<uint32_t>(foreign.size())));
    COL_RETURN_IF_ERROR(good());
    COL_RETURN_IF_ERROR(raw->WriteRaw(oversized, static_cast<uint32_t>(oversized.size())));
    COL_RETURN_IF_ERROR(good());
    COL_RETURN_IF_ERROR(raw->WriteRaw(garbage, static_cast<uint32_t>(garbage.size())));
  }
  for (uint64_t i = 0; i < c.tail; ++i) COL_RETURN_IF_ERROR(good());
  COL_RETURN_IF_ERROR(raw->WaitForAcknowledgments(kAckTimeout));
  std::printf("written %llu\n", static_cast<unsigned long long>(raw->written()));
  return Status::Ok();
}

Status RunWeights(Participant& p, const PeerConfig& c) {
  COL_ASSIGN_OR_RETURN(auto weights, Writer<WeightSnapshot>::Create(p, kWeights));
  for (uint64_t v = 1; v <= c.versions; ++v) {
    COL_RETURN_IF_ERROR(weights.Write(MakeWeights(c.weights_bytes, v)));
  }
  std::printf("published %llu\n", static_cast<unsigned long long>(c.versions));
  std::fflush(stdout);
  // Serve late joiners until the test closes our stdin.
  std::string line;
  while (std::getline(std::cin, line)) {
  }
  return Status::Ok();
}

int Main(int argc, char** argv) {
  PeerConfig c;
  CLI::App app("DDS test peer");
  app.add_option("mode", c.mode, "chunks | bad | weights")
      ->required()
      ->check(CLI::IsMember({"chunks", "bad", "weights"}));
  AddDdsFlags(app, &c.participant);
  app.add_option("--actor-id", c.actor_id, "actor id stamped on chunks");
  app.add_option("--count", c.count, "chunks to write");
  app.add_option("--weights-bytes", c.weights_bytes, "weight snapshot size");
  app.add_option("--versions", c.versions, "snapshots to publish");
  app.add_option("--rounds", c.rounds, "forged payloads per kind");
  CLI11_PARSE(app, argc, argv);
  if (Status s = SetupLogging("dds_peer", "warn"); !s.ok()) return 2;
  c.participant.name = "dds_peer/" + c.mode;

  auto participant = Participant::Create(c.participant);
  if (!participant.ok()) {
    std::fprintf(stderr, "dds_peer: %s\n", participant.status().ToString().c_str());
    return 1;
  }
  Status s = c.mode == "chunks" ? RunChunks(**participant, c)
             : c.mode == "bad"  ? RunBad(**participant, c)
                                : RunWeights(**participant, c);
  if (!s.ok()) {
    std::fprintf(stderr, "dds_peer %s: %s\n", c.mode.c_str(), s.ToString().c_str());
    return 1;
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace
}  // namespace col::dds::testing

int main(int argc, char** argv) { return col::dds::testing::Main(argc, argv); }
