// libFuzzer target: the learner checkpoint (learner/train/metrics.h
// ReadLearnerCheckpoint, then Learner::Restore), as col-train --resume and
// col-learner resume, for a CoL learner on LunarLanderContinuous with the
// hidden widths of the seed run (16, 16: tests/fuzz/make_seeds.sh). Input:
// fuzz_util.h CheckpointInput (byte 0 even: the whole file; odd: the
// LearnerCheckpoint payload in a correct envelope). A restored learner must take
// an update and give its weights.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>

#include "envsim/environment.h"
#include "learner/learner.h"
#include "learner/tools/bench_update.h"
#include "learner/train/metrics.h"
#include "learner/train/train_config.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

// Serves synthetic batches of the lander's shape.
class SyntheticReplay : public col::ReplayClient {
 public:
  col::Status Insert(const col::TransitionChunk&) override { return col::Status::Ok(); }
  col::Result<bool> Sample(const col::SampleSpec& spec, col::Batch* out) override {
    *out = col::learner::SyntheticBatch(spec.batch_size, 8, 2, spec.batch_size / 4, 0.1f, 1);
    return true;
  }
  col::Status UpdatePriorities(std::span<const uint64_t>, std::span<const float>) override {
    return col::Status::Ok();
  }
  uint64_t inserts_total() const override { return 0; }
};

const col::EnvironmentSpec& LanderSpec() {
  static const col::EnvironmentSpec* spec = [] {
    auto env = col::envsim::MakeEnvironment("lunar-lander-continuous");
    if (!env.ok()) std::abort();
    return new col::EnvironmentSpec((*env)->spec());
  }();
  return *spec;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  col::fuzz::QuietLogging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static col::fuzz::FuzzFile file("learner.ckpt");
  const std::string& path =
      file.Write(col::fuzz::CheckpointInput(col::learner::kLearnerCheckpointFormat, data, size));
  auto checkpoint = col::learner::ReadLearnerCheckpoint(path);
  if (!checkpoint.ok()) return 0;

  col::learner::TrainConfig config;
  config.learner.actor_hidden = {16, 16};
  config.learner.critic_hidden = {16, 16};
  config.learner.batch_size = 16;
  SyntheticReplay replay;
  col::learner::LearnerOptions options;
  options.env_steps = [] { return uint64_t{0}; };
  auto learner = col::learner::Learner::Create(config, LanderSpec(), &replay, options);
  if (!learner.ok()) std::abort();
  if (!(*learner)->Restore(*checkpoint).ok()) return 0;
  (void)(*learner)->Step(col::learner::Phase::kTrain);
  (void)(*learner)->Variables().ByteSizeLong();
  return 0;
}
