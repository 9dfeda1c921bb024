// DAPG through col-train's flags and schedule: a bad config names the field,
// the resolved config loads back, and a short run on lunar-lander-continuous
// (BC pre-training, a few on-policy iterations of few trajectories) runs end to
// end, writing metrics.csv with CoL's columns and an evaluation of the mean.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "deploy/train/trainer.h"
#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/expert.h"
#include "idl/checkpoint_file.h"
#include "idl/proto/checkpoint.pb.h"
#include "learner/train/metrics.h"
#include "learner/train/train_command.h"

namespace col::learner {
namespace {

Status Load(const std::vector<std::string>& args, TrainConfig* config,
            std::string* toml = nullptr) {
  CLI::App app;
  TrainFlags flags(&app, config);
  std::vector<const char*> argv = {"col-train"};
  for (const auto& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), const_cast<char**>(argv.data()));
  } catch (const CLI::ParseError& e) {
    return InvalidArgument(e.what());
  }
  COL_RETURN_IF_ERROR(flags.Resolve());
  if (toml) *toml = flags.ToToml();
  return Status::Ok();
}

std::string Refusal(const std::vector<std::string>& args) {
  TrainConfig c;
  std::vector<std::string> all = args;
  all.push_back("--out");
  all.push_back("x");
  Status s = Load(all, &c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  return s.message();
}

TEST(DapgConfigTest, ABadConfigNamesTheField) {
  EXPECT_NE(Refusal({"--variant", "dapg", "--dapg-delta", "-1"}).find("dapg_delta"),
            std::string::npos);
  EXPECT_NE(Refusal({"--variant", "dapg", "--dapg-lambda1", "1.5"}).find("dapg_lambda1"),
            std::string::npos);
  EXPECT_NE(Refusal({"--variant", "dapg", "--dapg-cg-iterations", "0"}).find("dapg_cg_iterations"),
            std::string::npos);
  EXPECT_NE(Refusal({"--variant", "dapg", "--dapg-policy-hidden", "0"}).find("dapg_policy_hidden"),
            std::string::npos);
  EXPECT_NE(Refusal({"--variant", "dapg", "--num-envs", "2"}).find("num_envs"), std::string::npos);
  EXPECT_NE(Refusal({"--variant", "dapg", "--noise", "gaussian"}).find("noise"), std::string::npos);
  EXPECT_NE(Refusal({"--variant", "dapg", "--selector", "uniform"}).find("selector"),
            std::string::npos);
  // Another family's keys are refused, naming the key.
  EXPECT_NE(Refusal({"--variant", "dapg", "--lambda-bc", "2"}).find("lambda_bc"),
            std::string::npos);
  EXPECT_NE(Refusal({"--variant", "col", "--dapg-delta", "0.1"}).find("dapg_delta"),
            std::string::npos);
  EXPECT_NE(Refusal({"--noise", "policy"}).find("noise"), std::string::npos);
}

TEST(DapgConfigTest, DefaultsAndTheResolvedTomlLoadBack) {
  TrainConfig a;
  std::string toml;
  ASSERT_TRUE(Load({"--variant", "dapg", "--dapg-delta", "0.1", "--out", "x"}, &a, &toml).ok());
  EXPECT_TRUE(IsDapg(a));
  EXPECT_EQ(a.noise, "policy");  // the variant's default
  EXPECT_EQ(ReplaySelectorFor(a), "queue");
  EXPECT_DOUBLE_EQ(a.dapg.delta, 0.1);
  EXPECT_DOUBLE_EQ(a.dapg.gamma, 0.995);
  EXPECT_DOUBLE_EQ(a.dapg.gae_lambda, 0.97);
  EXPECT_EQ(a.dapg.cg_iterations, 10);
  EXPECT_DOUBLE_EQ(a.dapg.lambda0, 0.01);
  EXPECT_FLOAT_EQ(a.dapg.min_log_std, -3.0f);
  EXPECT_NE(toml.find("dapg_delta = 0.1"), std::string::npos) << toml;
  EXPECT_EQ(toml.find("lambda_bc"), std::string::npos) << toml;  // not a DAPG setting
  const auto path =
      std::filesystem::temp_directory_path() / ("dapg." + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << toml;
  TrainConfig b;
  std::string toml2;
  Status s = Load({"--config", path.string(), "--out", "x"}, &b, &toml2);
  std::filesystem::remove(path);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(toml2, toml);
  // A CoL config's resolved TOML has no DAPG keys.
  TrainConfig c;
  ASSERT_TRUE(Load({"--out", "x"}, &c, &toml).ok());
  EXPECT_EQ(toml.find("dapg_"), std::string::npos);
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

TEST(DapgTrainTest, AShortColTrainRunWritesCoLsMetricsColumns) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("col-dapg." + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    auto env = envsim::MakeEnvironment("lunar-lander-continuous");
    auto expert = envsim::MakeExpert("lunar-lander-continuous", "heuristic");
    ASSERT_TRUE(env.ok() && expert.ok());
    std::vector<DemoEpisode> episodes;
    for (uint64_t seed = 0; seed < 2; ++seed) {
      episodes.push_back(*envsim::RecordEpisode(**env, **expert, seed));
    }
    DemoFileHeader header;
    *header.mutable_env() = (*env)->spec().ToProto();
    ASSERT_TRUE(envsim::WriteDemoFile((dir / "demos.pb").string(), header, episodes).ok());
  }
  TrainConfig c;
  ASSERT_TRUE(Load({"--variant",
                    "dapg",
                    "--demos",
                    (dir / "demos.pb").string(),
                    "--out",
                    (dir / "run").string(),
                    "--env-steps",
                    "1500",
                    "--seed",
                    "3",
                    "--dapg-trajectories-per-iteration",
                    "3",
                    "--eval-every",
                    "100000",
                    "--eval-episodes",
                    "2",
                    "--log-every",
                    "1",
                    "--progress-seconds",
                    "1e9"},
                   &c)
                  .ok());
  const Status s = train::RunTraining(c, "variant = \"dapg\"\n");
  ASSERT_TRUE(s.ok()) << s.ToString();

  const auto rows = ReadCsv((dir / "run" / "metrics.csv").string());
  ASSERT_GE(rows.size(), 4u);
  std::vector<std::string> header;
  std::stringstream hs(RunWriter::kMetricsHeader);
  for (std::string cell; std::getline(hs, cell, ',');) header.push_back(cell);
  EXPECT_EQ(rows[0], header);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<size_t>(it - header.begin());
  };
  int pretrain = 0, train_rows = 0, evals = 0;
  uint64_t last_updates = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), header.size()) << "row " << i;
    const std::string& phase = rows[i][column("phase")];
    pretrain += phase == "pretrain";
    train_rows += phase == "train";
    evals += !rows[i][column("eval_return_mean")].empty();
    const uint64_t updates = std::stoull(rows[i][column("updates")]);
    EXPECT_GE(updates, last_updates);
    last_updates = updates;
  }
  EXPECT_GT(pretrain, 0);
  EXPECT_GT(train_rows, 0);
  EXPECT_GE(evals, 2);  // after pre-training and at the end
  // Pre-training: 5 epochs over the demonstrations in minibatches of 32; then
  // one update per iteration of 3 trajectories until 1500 env steps.
  const std::string& final_row_steps = rows.back()[column("env_steps")];
  EXPECT_GE(std::stoull(final_row_steps), 1500u);
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "checkpoints" / "learner.ckpt"));

  // The actor acted with the Gaussian policy (std exp(0) = 1 at first), and the
  // agent rows keep the sampled actions unclipped: many lie outside [-1, 1]; all
  // were handed to the learner (the queue holds none).
  auto payload =
      ReadCheckpointFile((dir / "run" / "checkpoints" / "replay.ckpt").string(), "col.replay.v1");
  ASSERT_TRUE(payload.ok()) << payload.status().ToString();
  ReplayCheckpoint replay;
  ASSERT_TRUE(replay.ParseFromString(*payload));
  ASSERT_GE(replay.agent().size(), 1500u);
  int outside = 0;
  for (float a : replay.agent().action()) outside += std::fabs(a) > 1.0f;
  EXPECT_GT(outside, replay.agent().action_size() / 10);
  EXPECT_EQ(replay.selector(), "queue");
  EXPECT_EQ(replay.priorities().queue_pending_item_id_size(), 0);
  EXPECT_EQ(replay.priorities().queue_dropped(), 0u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace col::learner
