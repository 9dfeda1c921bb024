// col-train resumes bit-for-bit: a run stopped at a checkpoint and resumed ends
// with exactly the networks, Adam state and replay of a run that never stopped.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "deploy/train/trainer.h"
#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/expert.h"
#include "idl/checkpoint_file.h"
#include "idl/proto/checkpoint.pb.h"
#include "replay/checkpoint.h"

namespace col::learner {
namespace {

std::string TempDir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / (name + "." + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

std::string RecordDemos(const std::string& dir) {
  auto env = envsim::MakeEnvironment("lunar-lander-continuous");
  auto expert = envsim::MakeExpert("lunar-lander-continuous", "heuristic");
  EXPECT_TRUE(env.ok() && expert.ok());
  std::vector<DemoEpisode> episodes;
  for (uint64_t seed = 0; seed < 2; ++seed)
    episodes.push_back(*envsim::RecordEpisode(**env, **expert, seed));
  DemoFileHeader header;
  *header.mutable_env() = (*env)->spec().ToProto();
  const std::string path = dir + "/demos.pb";
  EXPECT_TRUE(envsim::WriteDemoFile(path, header, episodes).ok());
  return path;
}

TrainConfig SmallRun(const std::string& demos, const std::string& out, int64_t env_steps) {
  TrainConfig c;
  c.demos = demos;
  c.out = out;
  c.seed = 5;
  c.env_steps = env_steps;
  c.eval_every = 1000;
  c.eval_episodes = 1;
  c.checkpoint_every = 1000;
  c.log_every = 500;
  c.min_replay_size = 200;
  c.progress_seconds = 1e9;
  c.learner.actor_hidden = {32, 32};
  c.learner.critic_hidden = {32, 32};
  c.learner.batch_size = 32;
  c.learner.pretrain_steps = 100;
  c.learner.reward_scale = 0.01f;
  return c;
}

LearnerCheckpoint ReadLearner(const std::string& out) {
  auto payload = ReadCheckpointFile(out + "/checkpoints/learner.ckpt", "col.learner.v1");
  EXPECT_TRUE(payload.ok()) << payload.status().ToString();
  LearnerCheckpoint ck;
  EXPECT_TRUE(ck.ParseFromString(*payload));
  return ck;
}

void ExpectSameTensors(const WeightSnapshot& a, const WeightSnapshot& b, const char* what) {
  ASSERT_EQ(a.tensors_size(), b.tensors_size()) << what;
  for (int i = 0; i < a.tensors_size(); ++i) {
    ASSERT_EQ(a.tensors(i).data_size(), b.tensors(i).data_size()) << what;
    for (int k = 0; k < a.tensors(i).data_size(); ++k) {
      ASSERT_EQ(a.tensors(i).data(k), b.tensors(i).data(k))
          << what << " tensor " << a.tensors(i).name() << " element " << k;
    }
  }
}

TEST(ResumeTest, StoppedAndResumedRunEqualsUninterruptedRun) {
  const std::string dir = TempDir("col-resume");
  const std::string demos = RecordDemos(dir);

  TrainConfig straight = SmallRun(demos, dir + "/straight", 2000);
  ASSERT_TRUE(train::RunTraining(straight, "").ok());

  TrainConfig first = SmallRun(demos, dir + "/resumed", 1000);
  ASSERT_TRUE(train::RunTraining(first, "").ok());
  TrainConfig second = SmallRun(demos, dir + "/resumed", 2000);
  second.resume = true;
  ASSERT_TRUE(train::RunTraining(second, "").ok());

  const LearnerCheckpoint a = ReadLearner(dir + "/straight");
  const LearnerCheckpoint b = ReadLearner(dir + "/resumed");
  EXPECT_EQ(a.learner_step(), b.learner_step());
  EXPECT_EQ(a.env_steps(), 2000u);
  EXPECT_EQ(b.env_steps(), 2000u);
  EXPECT_GT(a.learner_step(), 100u + 500u);
  ExpectSameTensors(a.actor(), b.actor(), "actor");
  ExpectSameTensors(a.critic(), b.critic(), "critic");
  ExpectSameTensors(a.actor_target(), b.actor_target(), "actor_target");
  ExpectSameTensors(a.critic_target(), b.critic_target(), "critic_target");
  ASSERT_EQ(a.actor_adam().m_size(), b.actor_adam().m_size());
  for (int i = 0; i < a.actor_adam().m_size(); ++i) {
    ASSERT_EQ(a.actor_adam().m(i).SerializeAsString(), b.actor_adam().m(i).SerializeAsString());
  }

  auto ra = replay::ReadCheckpoint(dir + "/straight/checkpoints/replay.ckpt");
  auto rb = replay::ReadCheckpoint(dir + "/resumed/checkpoints/replay.ckpt");
  ASSERT_TRUE(ra.ok() && rb.ok());
  EXPECT_EQ(ra->agent().SerializeAsString(), rb->agent().SerializeAsString());
  EXPECT_EQ(ra->next_item_id(), rb->next_item_id());

  // The resumed run's metrics continue the file: no second header, rows up to 2000.
  std::ifstream in(dir + "/resumed/metrics.csv");
  std::string line;
  int headers = 0;
  std::string last;
  while (std::getline(in, line)) {
    headers += line.rfind("env_steps,", 0) == 0;
    last = line;
  }
  EXPECT_EQ(headers, 1);
  EXPECT_EQ(last.rfind("2000,", 0), 0u) << last;
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

TEST(ResumeTest, MissingDemosAndMismatchedFilesAreRefusedBeforeWork) {
  const std::string dir = TempDir("col-refuse");
  TrainConfig c = SmallRun("", dir + "/run", 100);
  Status no_demos = train::RunTraining(c, "");
  EXPECT_EQ(no_demos.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_demos.message().find("--demos"), std::string::npos) << no_demos.ToString();

  // Quadrotor demonstrations for a LunarLander run: refused, naming the mismatch.
  auto env = envsim::MakeEnvironment("quadrotor-landing");
  auto expert = envsim::MakeExpert("quadrotor-landing", "heuristic");
  ASSERT_TRUE(env.ok() && expert.ok());
  DemoFileHeader header;
  *header.mutable_env() = (*env)->spec().ToProto();
  ASSERT_TRUE(
      envsim::WriteDemoFile(dir + "/quad.pb", header, {*envsim::RecordEpisode(**env, **expert, 0)})
          .ok());
  c.demos = dir + "/quad.pb";
  Status mismatch = train::RunTraining(c, "");
  EXPECT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.message().find("quadrotor-landing"), std::string::npos) << mismatch.ToString();
  EXPECT_FALSE(std::filesystem::exists(dir + "/run/metrics.csv"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace col::learner
