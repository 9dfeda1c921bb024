// fuzz_seed_maker: turns the real files of a short run (a demonstration file
// from col-env record, replay.ckpt and learner.ckpt from col-train) into the
// seed corpora of the fuzz targets, in the targets' input formats (fuzz_util.h
// CheckpointInput, one topic byte before a DDS payload, a bare WeightSnapshot
// body). Run by tests/fuzz/make_seeds.sh.
// Usage: fuzz_seed_maker DEMO_FILE CHECKPOINT_DIR SEED_DIR
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "envsim/demo_file.h"
#include "idl/checkpoint_file.h"
#include "idl/dds/wire.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/credit.pb.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
#include "learner/train/metrics.h"
#include "replay/checkpoint.h"

namespace {

namespace fs = std::filesystem;

void WriteFile(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}

// Mode byte 0 + the whole file, and mode byte 1 + its payload.
void CheckpointSeeds(const std::string& file, const std::string& format, const fs::path& dir) {
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  WriteFile(dir / "file", std::string(1, '\0') + bytes);
  auto payload = col::ReadCheckpointFile(file, format);
  if (!payload.ok()) {
    std::cerr << payload.status().ToString() << "\n";
    std::exit(1);
  }
  WriteFile(dir / "payload", std::string(1, '\1') + *payload);
}

// dds_payload_fuzz's input: the topic's index, then the encoded payload.
void PayloadSeed(const fs::path& dir, int topic, const google::protobuf::Message& message) {
  std::string bytes(1 + col::dds::EncodedSize(message), '\0');
  bytes[0] = static_cast<char>(topic);
  col::dds::EncodePayload(message, reinterpret_cast<uint8_t*>(bytes.data()) + 1, bytes.size() - 1);
  WriteFile(dir / ("topic" + std::to_string(topic)), bytes);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: fuzz_seed_maker DEMO_FILE CHECKPOINT_DIR SEED_DIR\n";
    return 2;
  }
  const std::string demos = argv[1];
  const fs::path ckpt = argv[2], seeds = argv[3];
  auto demo = col::envsim::ReadDemoFile(demos);
  if (!demo.ok() || demo->episodes.empty()) {
    std::cerr << demos << ": " << demo.status().ToString() << "\n";
    return 1;
  }
  fs::create_directories(seeds / "demo_file");
  fs::copy_file(demos, seeds / "demo_file" / "demos.pb", fs::copy_options::overwrite_existing);
  CheckpointSeeds(ckpt / "replay.ckpt", col::replay::kReplayCheckpointFormat,
                  seeds / "replay_checkpoint");
  CheckpointSeeds(ckpt / "learner.ckpt", col::learner::kLearnerCheckpointFormat,
                  seeds / "learner_checkpoint");

  auto learner = col::learner::ReadLearnerCheckpoint(ckpt / "learner.ckpt");
  if (!learner.ok()) {
    std::cerr << learner.status().ToString() << "\n";
    return 1;
  }
  // The actor's snapshot as the learner publishes it (Learner::Variables).
  col::WeightSnapshot weights = learner->actor();
  weights.set_version(learner->learner_step());
  WriteFile(seeds / "weight_snapshot" / "actor", weights.SerializeAsString());

  // One real message per topic where a run file holds one; the others a
  // small message with its usual fields.
  const col::DemoEpisode& episode = demo->episodes.front();
  const fs::path dds = seeds / "dds_payload";
  col::TransitionChunk chunk;
  *chunk.mutable_env() = demo->header.env();
  chunk.set_num_steps(episode.num_steps());
  *chunk.mutable_obs() = episode.obs();
  *chunk.mutable_action() = episode.action();
  *chunk.mutable_reward() = episode.reward();
  *chunk.mutable_next_obs() = episode.next_obs();
  *chunk.mutable_terminal() = episode.terminal();
  *chunk.mutable_truncated() = episode.truncated();
  chunk.set_incarnation(0x1234);
  PayloadSeed(dds, 0, chunk);
  col::EpisodeSummary summary;
  summary.set_episode_return(-12.5);
  PayloadSeed(dds, 1, summary);
  PayloadSeed(dds, 2, weights);
  col::SampleRequest request;
  request.set_batch_size(512);
  PayloadSeed(dds, 3, request);
  PayloadSeed(dds, 4, col::SampleBatch());
  PayloadSeed(dds, 5, col::PriorityUpdate());
  col::Demonstration demonstration;
  *demonstration.mutable_env() = demo->header.env();
  demonstration.set_source("scripted:heuristic");
  *demonstration.mutable_episode() = episode;
  PayloadSeed(dds, 6, demonstration);
  PayloadSeed(dds, 7, col::Stats());
  PayloadSeed(dds, 8, col::Control());
  PayloadSeed(dds, 9, col::InsertCredit());
  return 0;
}
