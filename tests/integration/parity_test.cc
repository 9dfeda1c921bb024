// Parity between one process and many: col-train and col-launch (col-replay,
// col-learner, 2 actors, 1 evaluator over DDS) run the same short CoL config,
// and both metrics.csv files must have the same columns with the same
// definitions: pre-training rows every log_every updates ending at exactly
// pretrain_steps, interval-mean losses in every row that follows updates, rates
// (over the interval since the previous row) in every RL row, evaluation rows,
// and a final row at the env-step budget. The first evaluation in each run is of
// the weights at the end of pre-training (learner_step == pretrain_steps).
// Under ASan+UBSan (COL_SANITIZED) the runs are smaller and get longer deadlines.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/dds/domain_lease.h"
#include "tests/integration/launch_util.h"

namespace col {
namespace {

using integration::ChildProcess;
using integration::ReadFile;
using std::chrono::seconds;

using integration::kSanitized;
constexpr int kPretrainSteps = kSanitized ? 200 : 400;
// Pre-training rows every kLogEvery updates, so the last one is at kPretrainSteps.
constexpr int kLogEvery = kPretrainSteps / 2;
constexpr int kEnvSteps = kSanitized ? 2000 : 3000;
constexpr int kEvalEvery = 1000;
constexpr int kEvalEpisodes = 2;
constexpr int kBatchSize = kSanitized ? 32 : 64;
// How long one run may take before the test gives up on it.
constexpr seconds kRunDeadline{kSanitized ? 400 : 150};

// A CSV file: its header and rows, cells by column name.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  static Csv Read(const std::string& path) {
    Csv csv;
    std::istringstream lines(ReadFile(path));
    for (std::string line; std::getline(lines, line);) {
      std::vector<std::string> cells;
      std::stringstream ls(line);
      for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
      if (!line.empty() && line.back() == ',') cells.push_back("");
      if (csv.header.empty()) {
        csv.header = std::move(cells);
      } else {
        csv.rows.push_back(std::move(cells));
      }
    }
    return csv;
  }
  // The index of `column`, or -1.
  int Column(const std::string& column) const {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == column) return static_cast<int>(i);
    }
    return -1;
  }
  const std::string& Cell(size_t row, const std::string& column) const {
    static const std::string kMissing;
    const int c = Column(column);
    if (c < 0 || static_cast<size_t>(c) >= rows[row].size()) return kMissing;
    return rows[row][static_cast<size_t>(c)];
  }
  // The cell as a number; nullopt when empty or not a number.
  std::optional<double> Number(size_t row, const std::string& column) const {
    const std::string& s = Cell(row, column);
    if (s.empty()) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size()) return std::nullopt;
    return v;
  }
  double Value(size_t row, const std::string& column) const {
    return Number(row, column).value_or(std::nan(""));
  }
  // "row N: a,b,c" for failure messages.
  std::string Show(size_t row) const {
    std::string out = "row " + std::to_string(row + 1) + ": ";
    for (size_t i = 0; i < rows[row].size(); ++i) out += (i ? "," : "") + rows[row][i];
    return out;
  }
};

// `who`'s metrics.csv means what the other's does. `exact_budget`: the final
// row is at exactly env_steps (col-train's schedule); otherwise at or past it
// (col-learner counts the replay's inserts, which go on while it takes a batch).
void CheckMetrics(const std::string& who, const Csv& m, bool exact_budget) {
  SCOPED_TRACE(who + " metrics.csv");
  for (const char* column :
       {"env_steps", "updates", "phase", "wall_s", "eval_return_mean", "eval_return_stderr",
        "loss_q", "loss_actor", "loss_bc", "q_mean", "updates_per_s", "env_steps_per_s"}) {
    ASSERT_GE(m.Column(column), 0) << "no column " << column;
  }
  ASSERT_FALSE(m.rows.empty());

  // Pre-training rows: every log_every updates, the last at exactly pretrain_steps.
  std::set<int> pretrain_updates;
  std::optional<size_t> last_pretrain;
  for (size_t i = 0; i < m.rows.size(); ++i) {
    if (m.Cell(i, "phase") != "pretrain") continue;
    const double u = m.Value(i, "updates");
    EXPECT_EQ(std::fmod(u, kLogEvery), 0.0) << "a pre-training row off the log_every grid\n"
                                            << m.Show(i);
    EXPECT_LE(u, kPretrainSteps) << "pre-training ran past its budget\n" << m.Show(i);
    EXPECT_EQ(m.Value(i, "env_steps"), 0) << m.Show(i);
    pretrain_updates.insert(static_cast<int>(u));
    last_pretrain = i;
  }
  for (int u = kLogEvery; u <= kPretrainSteps; u += kLogEvery) {
    EXPECT_TRUE(pretrain_updates.count(u)) << "no pre-training row at " << u << " updates";
  }
  ASSERT_TRUE(last_pretrain.has_value()) << "no pre-training row";
  EXPECT_EQ(m.Value(*last_pretrain, "updates"), kPretrainSteps) << m.Show(*last_pretrain);

  // Losses: interval means, filled in every row whose interval had updates;
  // rates: the interval's, in every RL row after the first RL update.
  bool rl_updated = false;
  double prev_updates = 0, prev_env = 0, prev_wall = 0;
  for (size_t i = 0; i < m.rows.size(); ++i) {
    const double updates = m.Value(i, "updates"), env = m.Value(i, "env_steps");
    const double wall = m.Value(i, "wall_s");
    const double ups = m.Value(i, "updates_per_s"), eps = m.Value(i, "env_steps_per_s");
    ASSERT_TRUE(std::isfinite(updates) && std::isfinite(env) && std::isfinite(wall)) << m.Show(i);
    EXPECT_GE(updates, prev_updates) << m.Show(i);
    EXPECT_GE(env, prev_env) << m.Show(i);
    EXPECT_GE(wall, prev_wall) << m.Show(i);
    if (updates > prev_updates) {
      for (const char* loss : {"loss_q", "loss_actor", "loss_bc", "q_mean"}) {
        EXPECT_TRUE(std::isfinite(m.Value(i, loss))) << loss << " not filled\n" << m.Show(i);
      }
      // Both are means of squares: 0 is the "no updates" placeholder.
      EXPECT_GT(m.Value(i, "loss_q"), 0) << m.Show(i);
      EXPECT_GT(m.Value(i, "loss_bc"), 0) << m.Show(i);
    }
    if (updates > kPretrainSteps) rl_updated = true;
    if (rl_updated && m.Cell(i, "phase") == "train") {
      EXPECT_GT(ups, 0) << "updates_per_s not filled in an RL row\n" << m.Show(i);
      EXPECT_GT(eps, 0) << "env_steps_per_s not filled in an RL row\n" << m.Show(i);
    }
    // The same definition everywhere: the change since the previous row over the
    // wall time since it (wall_s has 3 decimals; allow 2 ms and 5 %).
    const double dt = wall - prev_wall;
    if (dt >= 0.1) {
      for (const auto& [rate, delta] :
           {std::pair{ups, updates - prev_updates}, std::pair{eps, env - prev_env}}) {
        EXPECT_NEAR(rate * dt, delta, 0.05 * delta + 0.002 * rate + 0.1)
            << "a rate that is not (change since the previous row) / (wall time since it)\n"
            << (i > 0 ? m.Show(i - 1) + "\n" : "") << m.Show(i);
      }
    }
    prev_updates = updates;
    prev_env = env;
    prev_wall = wall;
  }
  EXPECT_TRUE(rl_updated) << "no RL update in the run";

  // The final row: at the budget, after the last update.
  const size_t last = m.rows.size() - 1;
  if (exact_budget) {
    EXPECT_EQ(m.Value(last, "env_steps"), kEnvSteps) << "no final row\n" << m.Show(last);
  } else {
    EXPECT_GE(m.Value(last, "env_steps"), kEnvSteps) << "no final row\n" << m.Show(last);
  }
  EXPECT_EQ(m.Cell(last, "phase"), "train") << m.Show(last);

  int evaluations = 0;
  for (size_t i = 0; i < m.rows.size(); ++i) {
    if (!m.Number(i, "eval_return_mean")) continue;
    ++evaluations;
    EXPECT_TRUE(m.Number(i, "eval_return_stderr").has_value()) << m.Show(i);
  }
  EXPECT_GE(evaluations, 1) << "no evaluation row";
}

// The first evaluation's episodes are of the weights at the end of pre-training.
void CheckFirstEvaluation(const std::string& who, const Csv& e) {
  SCOPED_TRACE(who + " episodes.csv");
  ASSERT_GE(e.Column("evaluation"), 0);
  ASSERT_GE(e.Column("learner_step"), 0);
  int seen = 0;
  for (size_t i = 0; i < e.rows.size() && seen < kEvalEpisodes; ++i) {
    if (e.Cell(i, "evaluation") != "1") continue;
    ++seen;
    EXPECT_EQ(e.Value(i, "learner_step"), kPretrainSteps)
        << "the first evaluation is not of the pre-trained weights\n"
        << e.Show(i);
  }
  EXPECT_EQ(seen, kEvalEpisodes) << "fewer evaluation episodes than one evaluation";
}

class ParityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = dds::testing::LeaseDomainId();
    dir_ = (std::filesystem::temp_directory_path() / ("col-parity." + std::to_string(::getpid())))
               .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    demos_ = dir_ + "/demos.pb";
    const Status demos = integration::WriteHeuristicDemos(demos_, 3);
    ASSERT_TRUE(demos.ok()) << demos.ToString();
    for (const auto& f : integration::ShmFilesOfDomain(domain_)) shm_before_.insert(f);
  }
  void TearDown() override {
    integration::RemoveUnusedPortsOfDomain(domain_, shm_before_);
    std::filesystem::remove_all(dir_);
  }

  // The config both runs share (col-train's flags; col-launch takes the same).
  std::vector<std::string> Config(const std::string& out) const {
    std::vector<std::string> args = {"--config",
                                     std::string(COL_CONFIG_DIR) + "/col-lunar-dense.toml",
                                     "--demos",
                                     demos_,
                                     "--out",
                                     out,
                                     "--seed",
                                     "0",
                                     "--pretrain-steps",
                                     std::to_string(kPretrainSteps),
                                     "--env-steps",
                                     std::to_string(kEnvSteps),
                                     "--log-every",
                                     std::to_string(kLogEvery),
                                     "--eval-every",
                                     std::to_string(kEvalEvery),
                                     "--eval-episodes",
                                     std::to_string(kEvalEpisodes),
                                     "--min-replay-size",
                                     "200",
                                     "--batch-size",
                                     std::to_string(kBatchSize),
                                     "--checkpoint-every",
                                     "0",
                                     "--progress-seconds",
                                     "1"};
    for (const char* flag : {"--actor-hidden", "--critic-hidden"}) {
      args.insert(args.end(), {flag, "32", "32"});
    }
    return args;
  }

  int domain_ = 0;
  std::string dir_, demos_;
  std::set<std::string> shm_before_;  // the domain's shared-memory files before the test
};

TEST_F(ParityTest, OneProcessAndManyWriteTheSameMetrics) {
  using Clock = std::chrono::steady_clock;
  const std::string one = dir_ + "/one", many = dir_ + "/many";
  const auto t0 = Clock::now();
  {
    ChildProcess train(COL_TRAIN_BIN, Config(one), dir_ + "/train.log");
    ASSERT_GT(train.pid(), 0);
    ASSERT_EQ(train.Wait(kRunDeadline), 0) << ReadFile(dir_ + "/train.log");
  }
  const auto t1 = Clock::now();
  {
    std::vector<std::string> args = Config(many);
    args.insert(args.end(),
                {"--actors", "2", "--evaluators", "1", "--dds-domain", std::to_string(domain_),
                 "--max-seconds", std::to_string(kRunDeadline.count() - 10), "--no-plot"});
    ChildProcess launch(COL_LAUNCH_BIN, args, dir_ + "/launch.log",
                        {"COL_DDS_DOMAIN=" + std::to_string(domain_)});
    ASSERT_GT(launch.pid(), 0);
    ASSERT_EQ(launch.Wait(kRunDeadline), 0) << ReadFile(dir_ + "/launch.log");
    EXPECT_EQ(ReadFile(dir_ + "/launch.log").find("time limit"), std::string::npos)
        << "col-launch stopped at --max-seconds, not at the budget";
  }
  const auto t2 = Clock::now();
  std::printf("col-train %.1f s, col-launch %.1f s\n",
              std::chrono::duration<double>(t1 - t0).count(),
              std::chrono::duration<double>(t2 - t1).count());

  const Csv train = Csv::Read(one + "/metrics.csv");
  const Csv learner = Csv::Read(many + "/metrics.csv");
  EXPECT_EQ(train.header, learner.header) << "col-train and col-learner write different columns";
  CheckMetrics("col-train", train, /*exact_budget=*/true);
  CheckMetrics("col-learner", learner, /*exact_budget=*/false);
  CheckFirstEvaluation("col-train", Csv::Read(one + "/episodes.csv"));
  CheckFirstEvaluation("col-launch", Csv::Read(many + "/episodes.csv"));

  // Nothing of either run is left running or in the domain's shared memory.
  EXPECT_TRUE(integration::ProcessesMentioning(dir_).empty());
  std::vector<std::string> left;
  for (const auto& f : integration::ShmFilesOfDomain(domain_)) {
    if (!shm_before_.count(f)) left.push_back(f);
  }
  EXPECT_EQ(left, std::vector<std::string>{});
}

}  // namespace
}  // namespace col
