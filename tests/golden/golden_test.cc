// col's behaviour pinned bit for bit: a short deterministic col-train run (clean
// demonstrations, seed 0, tests/golden/golden_run.toml) must reproduce the
// recorded metrics.csv and episodes.csv (every column but the wall-clock ones)
// and the digest of its final checkpoint (networks, targets, Adam moments, step
// counters, the replay's agent buffer). Refactors keep these; a change that moves
// the numbers on purpose re-records them in the same commit, with the reason:
//   COL_GOLDEN_RECORD=1 build/release/bin/golden_test
// The data depends on the floating-point code the compiler emits for this CPU
// (-march=native), so it is registered for the Release build only and records
// the CPU it was made on (model and vector extensions).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/expert.h"
#include "idl/checkpoint_file.h"
#include "idl/proto/checkpoint.pb.h"

namespace col {
namespace {

namespace fs = std::filesystem;

const std::string kData = std::string(COL_SOURCE_DIR_STR) + "/tests/golden";

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// The CSV without the columns whose values are wall-clock measurements.
std::string DeterministicColumns(const std::string& path, const std::vector<std::string>& drop) {
  std::ifstream in(path);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    const auto cells = Split(line);
    if (keep.empty()) {
      for (const auto& c : cells) {
        keep.push_back(std::find(drop.begin(), drop.end(), c) == drop.end());
      }
    }
    std::string row;
    for (size_t i = 0; i < cells.size(); ++i) {
      if (i < keep.size() && !keep[i]) continue;
      if (!row.empty()) row += ',';
      row += cells[i];
    }
    out += row + "\n";
  }
  return out;
}

uint64_t Fnv1a(const std::string& bytes, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string CheckpointDigest(const std::string& run) {
  auto payload = ReadCheckpointFile(run + "/checkpoints/learner.ckpt", "col.learner.v1");
  EXPECT_TRUE(payload.ok()) << payload.status().ToString();
  LearnerCheckpoint ck;
  EXPECT_TRUE(ck.ParseFromString(payload.ok() ? *payload : ""));
  std::ostringstream out;
  out << "learner_step " << ck.learner_step() << "\n";
  out << "env_steps " << ck.env_steps() << "\n";
  out << "actor " << std::hex << Fnv1a(ck.actor().SerializeAsString()) << "\n";
  out << "critic " << Fnv1a(ck.critic().SerializeAsString()) << "\n";
  out << "actor_target " << Fnv1a(ck.actor_target().SerializeAsString()) << "\n";
  out << "critic_target " << Fnv1a(ck.critic_target().SerializeAsString()) << "\n";
  out << "actor_adam " << Fnv1a(ck.actor_adam().SerializeAsString()) << "\n";
  out << "critic_adam " << Fnv1a(ck.critic_adam().SerializeAsString()) << "\n";
  auto replay = ReadCheckpointFile(run + "/checkpoints/replay.ckpt", "col.replay.v1");
  EXPECT_TRUE(replay.ok()) << replay.status().ToString();
  ReplayCheckpoint rk;
  EXPECT_TRUE(rk.ParseFromString(replay.ok() ? *replay : ""));
  out << "replay_agent " << Fnv1a(rk.agent().SerializeAsString()) << "\n";
  out << std::dec << "replay_next_item_id " << rk.next_item_id() << "\n";
  return out.str();
}

// The CPU model and the vector extensions -march=native compiles for: two
// "AMD EPYC" of other generations (AVX2 only, or AVX-512 too) round differently.
std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown", flags;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0 && model == "unknown") {
      model = line.substr(line.find(':') + 2);
    } else if (line.rfind("flags", 0) == 0 && flags.empty()) {
      flags.assign(1, ' ');
      flags += line.substr(line.find(':') + 2);
      flags += ' ';
    }
  }
  // Appended piecewise: GCC 12's -Wrestrict misfires on literal + string (PR105651).
  std::string out = model;
  for (const char* f : {"avx2", "fma", "avx512f", "avx512bw", "avx512vl", "avx512_bf16"}) {
    std::string needle(1, ' ');
    needle += f;
    needle += ' ';
    if (flags.find(needle) == std::string::npos) continue;
    out += out.size() == model.size() ? ';' : ' ';
    out += f;
  }
  return out;
}

TEST(GoldenTest, ShortCoLRunReproducesTheRecordedRunBitForBit) {
  const fs::path dir = fs::temp_directory_path() / ("col-golden." + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Clean heuristic demonstrations, seeds 0-4.
  auto env = envsim::MakeEnvironment("lunar-lander-continuous");
  auto expert = envsim::MakeExpert("lunar-lander-continuous", "heuristic");
  ASSERT_TRUE(env.ok() && expert.ok());
  std::vector<DemoEpisode> episodes;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    episodes.push_back(*envsim::RecordEpisode(**env, **expert, seed));
  }
  DemoFileHeader header;
  *header.mutable_env() = (*env)->spec().ToProto();
  const std::string demos = (dir / "demos.pb").string();
  ASSERT_TRUE(envsim::WriteDemoFile(demos, header, episodes).ok());

  const std::string run = (dir / "run").string();
  const std::string cmd = std::string(COL_TRAIN_BIN) + " --config " + kData +
                          "/golden_run.toml --demos " + demos + " --out " + run +
                          " --log-level warn > " + (dir / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadText((dir / "log.txt").string());

  // The intervention columns came after the recording; col-train has no pilot,
  // so they are 0 on every row (checked below) and left out of the pin. So did
  // the discounted-return and initial-value columns (tests/learner/run_files_test.cc
  // checks them); the pin shows that adding them changed nothing else.
  const std::string metrics = DeterministicColumns(
      run + "/metrics.csv", {"wall_s", "updates_per_s", "env_steps_per_s", "interventions",
                             "intervention_steps", "eval_discounted_return", "eval_initial_value"});
  const std::string interventions = DeterministicColumns(
      run + "/metrics.csv",
      {"env_steps", "updates", "phase", "wall_s", "train_return_mean", "eval_return_mean",
       "eval_return_stderr", "loss_q", "loss_actor", "loss_bc", "q_mean", "updates_per_s",
       "env_steps_per_s", "eval_discounted_return", "eval_initial_value"});
  const std::string episodes_csv = DeterministicColumns(
      run + "/episodes.csv", {"wall_time", "discounted_return", "initial_value"});
  const std::string digest = CheckpointDigest(run);

  if (std::getenv("COL_GOLDEN_RECORD") != nullptr) {
    std::ofstream(kData + "/metrics.csv") << metrics;
    std::ofstream(kData + "/episodes.csv") << episodes_csv;
    std::ofstream(kData + "/digest.txt") << digest;
    std::ofstream(kData + "/cpu.txt") << CpuModel() << "\n";
    GTEST_SKIP() << "recorded into " << kData;
  }
  const std::string recorded_on = ReadText(kData + "/cpu.txt");
  const std::string note =
      "recorded on CPU '" + recorded_on.substr(0, recorded_on.size() - 1) + "', this is '" +
      CpuModel() +
      "' (another CPU rounds differently: re-record on this one from the commit before your "
      "change, then check your change against it)";
  EXPECT_EQ(ReadText(kData + "/metrics.csv"), metrics) << note;
  {
    std::istringstream rows(interventions);
    std::string row;
    std::getline(rows, row);
    EXPECT_EQ(row, "interventions,intervention_steps");
    int n = 0;
    while (std::getline(rows, row)) {
      EXPECT_EQ(row, "0,0") << "row " << n;
      ++n;
    }
    EXPECT_GT(n, 0);
  }
  EXPECT_EQ(ReadText(kData + "/episodes.csv"), episodes_csv) << note;
  EXPECT_EQ(ReadText(kData + "/digest.txt"), digest) << note;
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace col
