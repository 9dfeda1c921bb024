// Runs the real col-env binary (built next to this test) and checks its files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "envsim/demo_file.h"
#include "tests/envsim/reference_data.h"

namespace col::envsim {
namespace {

// The build puts the binary's path in COL_ENV_BINARY (tests/envsim/CMakeLists.txt).
std::filesystem::path ColEnv() { return COL_ENV_BINARY; }

class ColEnvTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(ColEnv())) << ColEnv() << " not built";
    dir_ = std::filesystem::temp_directory_path() /
           ("col_env_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Runs col-env with `args`; returns its exit code and stdout in *out.
  int Run(const std::string& args, std::string* out = nullptr) {
    const std::filesystem::path stdout_path = dir_ / "stdout.txt";
    const std::string cmd = ColEnv().string() + " " + args + " >" + stdout_path.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    if (out) {
      std::ifstream in(stdout_path);
      out->assign(std::istreambuf_iterator<char>(in), {});
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::vector<std::string> Lines(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }

  std::filesystem::path dir_;
};

TEST_F(ColEnvTest, ListShowsTheLander) {
  std::string out;
  ASSERT_EQ(Run("list", &out), 0) << out;
  EXPECT_NE(out.find("lunar-lander-continuous "), std::string::npos) << out;
  EXPECT_NE(out.find("lunar-lander-continuous-sparse"), std::string::npos) << out;
}

TEST_F(ColEnvTest, RolloutWritesOneRowPerSeed) {
  const auto csv = dir_ / "h.csv";
  std::string out;
  ASSERT_EQ(Run("rollout --env LunarLanderContinuous-v2 --policy heuristic --seeds 0-2 --out " +
                    csv.string(),
                &out),
            0)
      << out;
  const auto lines = Lines(csv);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "seed,return,length,end");
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(lines[i + 1]);
    EXPECT_EQ(lines[i + 1].substr(0, 2), std::to_string(i) + ",");
    const double ret = std::stod(lines[i + 1].substr(2));
    EXPECT_GT(ret, 200.0);
    EXPECT_NE(lines[i + 1].find(",landed"), std::string::npos);
  }
  EXPECT_NE(out.find("mean="), std::string::npos);
  EXPECT_NE(out.find("landed=1.000"), std::string::npos) << out;
}

TEST_F(ColEnvTest, BadFlagsExitTwoWithAMessage) {
  std::string out;
  EXPECT_EQ(Run("rollout --env lunar-lander-continuous --bogus", &out), 2);
  EXPECT_NE(out.find("--bogus"), std::string::npos) << out;
  EXPECT_EQ(Run("rollout --env nope --seeds 0", &out), 2);
  EXPECT_NE(out.find("unknown environment 'nope'"), std::string::npos) << out;
  EXPECT_EQ(Run("rollout --env lunar-lander-continuous --seeds 9-3", &out), 2);
  EXPECT_NE(out.find("--seeds"), std::string::npos) << out;
  EXPECT_EQ(Run("rollout --env lunar-lander-continuous --policy constant:1", &out), 2);
  EXPECT_NE(out.find("action dim 2"), std::string::npos) << out;
  EXPECT_EQ(Run("bench --env lunar-lander-continuous --batch 0", &out), 2);
  EXPECT_EQ(Run("", &out), 2);
}

TEST_F(ColEnvTest, ResetInfoMatchesReference) {
  const auto csv = dir_ / "ri.csv";
  ASSERT_EQ(Run("reset-info --env lunar-lander-continuous --seeds 0-9 --out " + csv.string()), 0);
  const auto ref = testing::ReadReferenceCsv("reset_info.csv");
  const auto lines = Lines(csv);
  ASSERT_EQ(lines.size(), 11u);
  ASSERT_GE(ref.rows.size(), 10u);
  std::string header;
  for (int c = 0; c < 26; ++c) header += (c ? "," : "") + ref.header[c];
  EXPECT_EQ(lines[0], header);
  for (int r = 0; r < 10; ++r) {
    std::stringstream ss(lines[r + 1]);
    std::string cell;
    for (int c = 0; c < 26 && std::getline(ss, cell, ','); ++c) {
      EXPECT_EQ(std::stod(cell), std::stod(ref.rows[r][c])) << "row " << r << " col " << c;
    }
  }
}

TEST_F(ColEnvTest, RecordThenInspect) {
  const auto demos = dir_ / "demos.pb";
  std::string out;
  ASSERT_EQ(Run("record --env lunar-lander-continuous --expert heuristic --noise 0.05 "
                "--sluggish 0.1 --episodes 3 --seed 5 --out " +
                    demos.string(),
                &out),
            0)
      << out;
  auto file = ReadDemoFile(demos.string());
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  ASSERT_EQ(file->episodes.size(), 3u);
  EXPECT_EQ(file->header.env().name(), "lunar-lander-continuous");
  EXPECT_FLOAT_EQ(file->header.expert_noise(), 0.05f);
  EXPECT_EQ(file->episodes[0].seed(), 5u);
  EXPECT_EQ(file->episodes[2].seed(), 7u);
  ASSERT_EQ(Run("inspect " + demos.string(), &out), 0) << out;
  EXPECT_NE(out.find("total: episodes=3"), std::string::npos) << out;
  EXPECT_NE(out.find("expert=heuristic"), std::string::npos) << out;
  // Recording is reproducible: the same flags give the same episodes.
  const auto again = dir_ / "again.pb";
  ASSERT_EQ(Run("record --env lunar-lander-continuous --expert heuristic --noise 0.05 "
                "--sluggish 0.1 --episodes 3 --seed 5 --out " +
                again.string()),
            0);
  auto file2 = ReadDemoFile(again.string());
  ASSERT_TRUE(file2.ok());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(file2->episodes[i].episode_return(), file->episodes[i].episode_return());
    EXPECT_EQ(file2->episodes[i].num_steps(), file->episodes[i].num_steps());
  }
  EXPECT_EQ(Run("inspect " + (dir_ / "missing.pb").string(), &out), 1);
  EXPECT_NE(out.find("missing.pb"), std::string::npos) << out;
}

// --out may name folders that do not exist yet (docs/deploy.md records into
// demos/); a folder that cannot be made is a clear error, not a crash.
TEST_F(ColEnvTest, RecordCreatesTheOutputsFolders) {
  const auto demos = dir_ / "new" / "demos" / "h.pb";
  std::string out;
  ASSERT_EQ(Run("record --env lunar-lander-continuous --expert heuristic --episodes 1 --seed 0 "
                "--out " +
                    demos.string(),
                &out),
            0)
      << out;
  auto file = ReadDemoFile(demos.string());
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(file->episodes.size(), 1u);
  // A regular file where a folder should be.
  std::ofstream(dir_ / "plain") << "x";
  EXPECT_EQ(Run("record --env lunar-lander-continuous --expert heuristic --episodes 1 --seed 0 "
                "--out " +
                    (dir_ / "plain" / "h.pb").string(),
                &out),
            1);
  EXPECT_NE(out.find("cannot create"), std::string::npos) << out;
}

TEST_F(ColEnvTest, BenchPrintsStepsPerSecondLast) {
  std::string out;
  ASSERT_EQ(Run("bench --env lunar-lander-continuous --batch 2 --seconds 0.2", &out), 0) << out;
  const size_t pos = out.rfind("steps_per_s=");
  ASSERT_NE(pos, std::string::npos) << out;
  EXPECT_GT(std::stod(out.substr(pos + 12)), 0.0);
}

}  // namespace
}  // namespace col::envsim
