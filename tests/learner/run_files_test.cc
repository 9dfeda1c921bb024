// The run folder's CSV files and the progress line (learner/train).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "learner/col/col_learner.h"
#include "learner/train/metrics.h"
#include "learner/train/progress.h"
#include "tests/learner/test_util.h"

namespace col::learner {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string TempDir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / (name + "." + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  return p.string();
}

TEST(RunWriterTest, WritesHeadersRowsAndAppendsOnResume) {
  const std::string dir = TempDir("run_writer");
  {
    auto w = RunWriter::Open(dir, /*resume=*/false);
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    MetricsRow row;
    row.env_steps = 5000;
    row.updates = 22500;
    row.phase = "train";
    row.eval_return_mean = 231.5;
    row.eval_return_stderr = 4.25;
    ASSERT_TRUE((*w)->WriteMetrics(row).ok());
    EpisodeSummary e;
    e.set_actor_id(3);
    e.set_episode_id(7);
    e.set_episode_return(-12.5);
    e.set_length(140);
    e.set_end(END_CRASHED);
    ASSERT_TRUE((*w)->WriteEpisode(e).ok());
  }
  {
    auto w = RunWriter::Open(dir, /*resume=*/true);
    ASSERT_TRUE(w.ok());
    MetricsRow row;
    row.env_steps = 6000;
    row.phase = "train";
    ASSERT_TRUE((*w)->WriteMetrics(row).ok());
  }
  const std::string metrics = ReadAll(dir + "/metrics.csv");
  std::istringstream lines(metrics);
  std::string header, first, second, extra;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_EQ(header, RunWriter::kMetricsHeader);
  EXPECT_EQ(first.rfind("5000,22500,train,", 0), 0u) << first;
  EXPECT_NE(first.find(",231.5000,4.2500,"), std::string::npos) << first;
  // Optional cells are empty, not zero.
  EXPECT_EQ(second.rfind("6000,0,train,", 0), 0u) << second;
  EXPECT_NE(second.find(",,,"), std::string::npos) << second;
  EXPECT_FALSE(std::getline(lines, extra));  // the header was not written twice
  const std::string episodes = ReadAll(dir + "/episodes.csv");
  EXPECT_NE(episodes.find(",3,7,0,"), std::string::npos) << episodes;
  EXPECT_NE(episodes.find(",-12.5000,140,crashed,"), std::string::npos) << episodes;
  std::filesystem::remove_all(dir);
}

// A run folder of an older col (fewer columns) is not continued under this
// header: its rows would be read as the wrong columns.
TEST(RunWriterTest, AResumeOntoAnotherVersionsColumnsIsRefusedNamingTheFile) {
  const std::string dir = TempDir("run_writer_old");
  std::filesystem::create_directories(dir);
  const std::string old = "env_steps,updates,phase\n5000,22500,train\n";
  std::ofstream(dir + "/metrics.csv") << old;
  auto w = RunWriter::Open(dir, /*resume=*/true);
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(w.status().message().find(dir + "/metrics.csv"), std::string::npos)
      << w.status().ToString();
  EXPECT_NE(w.status().message().find("another version"), std::string::npos);
  EXPECT_EQ(ReadAll(dir + "/metrics.csv"), old) << "the file is left as it was";
  std::filesystem::remove_all(dir);
}

TEST(RunWriterTest, UnwritableFolderIsAClearError) {
  auto w = RunWriter::Open("/proc/col-cannot-write-here", false);
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.status().message().find("/proc/col-cannot-write-here"), std::string::npos);
}

TEST(ProgressLineTest, FormatsPhaseCountsEvalAndEta) {
  ProgressState s;
  s.phase = "train";
  s.env_steps = 100000;
  s.env_steps_total = 300000;
  s.updates = 70000;
  s.last_eval = 212.34;
  const std::string line = ProgressLine::Format(s, /*env_steps_per_s=*/1000, /*updates_per_s=*/500,
                                                /*elapsed_s=*/65);
  EXPECT_NE(line.find("train"), std::string::npos) << line;
  EXPECT_NE(line.find("env 100000/300000"), std::string::npos) << line;
  EXPECT_NE(line.find("upd 70000"), std::string::npos) << line;
  EXPECT_NE(line.find("eval 212.3"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 3m20s"), std::string::npos) << line;  // 200000 steps at 1000/s
  EXPECT_NE(line.find("1m05s"), std::string::npos) << line;

  s.phase = "pretrain";
  s.pretrain_done = 5000;
  s.pretrain_total = 20000;
  s.last_eval.reset();
  const std::string pre = ProgressLine::Format(s, 0, 1000, 5);
  EXPECT_NE(pre.find("pre 5000/20000"), std::string::npos) << pre;
  EXPECT_NE(pre.find("ETA 15s"), std::string::npos) << pre;
  EXPECT_NE(pre.find("eval -"), std::string::npos) << pre;
}

// A resumed run's first line counted the restored updates as this process's:
// "875580072 upd/s" after resuming a finished run. It counts from the resume.
TEST(ProgressLineTest, AResumedRunsFirstRateCountsOnlyItsOwnWork) {
  ProgressLine progress(0.0, /*interactive=*/false, /*env_steps=*/300000, /*updates=*/20000);
  ProgressState s;
  s.phase = "train";
  s.env_steps = 300000;
  s.updates = 20000;
  ::testing::internal::CaptureStderr();
  progress.Update(s, /*force=*/true);
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(out.find("| 0 st/s | 0 upd/s"), std::string::npos) << out;
}

// Issue 14: a replay restored to fewer inserts made col-launch print
// "8971934684332227584 st/s" (an unsigned wrap). A counter going back is 0 st/s.
TEST(ProgressLineTest, ACounterGoingBackIsARateOfZero) {
  ProgressLine progress(0.0, /*interactive=*/false);
  ProgressState s;
  s.phase = "train";
  s.env_steps = 50000;
  s.updates = 900;
  ::testing::internal::CaptureStderr();
  progress.Update(s, /*force=*/true);
  s.env_steps = 20000;  // a replay restored from an older checkpoint
  s.updates = 950;
  progress.Update(s, /*force=*/true);
  const std::string out = ::testing::internal::GetCapturedStderr();
  const size_t second = out.find('\n');
  ASSERT_NE(second, std::string::npos) << out;
  const std::string line = out.substr(second + 1);
  EXPECT_NE(line.find("env 20000"), std::string::npos) << line;
  EXPECT_NE(line.find("| 0 st/s"), std::string::npos) << line;
  EXPECT_EQ(line.find("e+"), std::string::npos) << line;
  for (const char* huge : {"18446744", "8971934"}) {
    EXPECT_EQ(line.find(huge), std::string::npos) << line;
  }
}

// `--progress-seconds 0` printed a line after every update (170k lines in a
// 300k-step run's log); it now means the forced last line only.
TEST(ProgressLineTest, AZeroPeriodPrintsOnlyTheForcedLine) {
  ProgressLine progress(0.0, /*interactive=*/false);
  ProgressState s;
  s.phase = "train";
  ::testing::internal::CaptureStderr();
  for (uint64_t i = 1; i <= 50; ++i) {
    s.env_steps = i;
    progress.Update(s);
  }
  progress.Update(s, /*force=*/true);
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(out.find("env 50"), std::string::npos) << out;
}

TEST(ProgressLineTest, StateComesFromTheLearnerAndTheCaller) {
  CoLConfig c;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.batch_size = 16;
  c.pretrain_steps = 123;
  auto learner = CoLLearner::Create(c, 4, 2);
  ASSERT_TRUE(learner.ok()) << learner.status().ToString();
  UpdateStats stats;
  for (uint64_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(
        (*learner)->Update(testing::MakeBatch(16, 4, 2, 16, i), Phase::kPretrain, &stats).ok());
  }
  ASSERT_TRUE((*learner)->Update(testing::MakeBatch(16, 4, 2, 4, 9), Phase::kTrain, &stats).ok());

  const ProgressState s = MakeProgressState("train", 4500, 9000, **learner, 17.5);
  EXPECT_EQ(s.phase, "train");
  EXPECT_EQ(s.env_steps, 4500u);
  EXPECT_EQ(s.env_steps_total, 9000u);
  EXPECT_EQ(s.updates, 4u);
  EXPECT_EQ(s.pretrain_done, 3u);
  EXPECT_EQ(s.pretrain_total, 123u);
  ASSERT_TRUE(s.last_eval.has_value());
  EXPECT_DOUBLE_EQ(*s.last_eval, 17.5);
  EXPECT_TRUE(s.extra.empty());
  EXPECT_FALSE(MakeProgressState("pretrain", 0, 0, **learner, std::nullopt).last_eval.has_value());
}

}  // namespace
}  // namespace col::learner
