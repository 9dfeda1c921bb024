// Every shipped config under deploy/configs loads through col-train's flags,
// resolves to its variant and passes validation; a bad key or value is refused
// with the field's name.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "learner/train/train_command.h"

namespace col::learner {
namespace {

std::string SourceDir() {
  const char* d = std::getenv("COL_SOURCE_DIR");
  return d ? d : ".";
}

// Parses `args` (argv without the program name) into a fresh TrainConfig.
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

TEST(ConfigsTest, EveryShippedConfigResolvesToItsVariant) {
  const auto dir = std::filesystem::path(SourceDir()) / "deploy" / "configs";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    ++n;
    TrainConfig c;
    Status s = Load({"--config", entry.path().string(), "--out", "/tmp/unused"}, &c);
    ASSERT_TRUE(s.ok()) << entry.path() << ": " << s.ToString();
    const std::string stem = entry.path().stem().string();
    EXPECT_EQ(stem.rfind(c.learner.variant + "-", 0), 0u)
        << stem << " has variant " << c.learner.variant;
    // The option from outside the paper has its own config, named for it.
    EXPECT_EQ(c.learner.q_filter, stem.find("-qfilter-") != std::string::npos) << stem;
    if (c.learner.variant == "dapg") {
      EXPECT_FALSE(c.demos.empty()) << stem;
      EXPECT_EQ(c.noise, "policy") << stem;
      EXPECT_EQ(c.dapg.trajectories_per_iteration, 200) << stem;
      EXPECT_DOUBLE_EQ(c.dapg.delta, 0.05) << stem;
      EXPECT_EQ(c.dapg.policy_hidden, (std::vector<int>{32, 32})) << stem;
      EXPECT_EQ(ReplaySelectorFor(c), "queue") << stem;
    } else if (c.learner.variant == "ddpg") {
      EXPECT_EQ(c.learner.batch_size, 64) << stem;
      EXPECT_EQ(c.learner.actor_hidden, (std::vector<int>{400, 300})) << stem;
      EXPECT_TRUE(c.demos.empty()) << stem;
    } else {
      EXPECT_FALSE(c.demos.empty()) << stem;
      EXPECT_EQ(c.learner.batch_size, 512) << stem;
    }
  }
  EXPECT_EQ(n, 25);  // 8 variants x 3 tasks, and CoL with the Q-filter on dense LunarLander
}

// Found by toml_config_fuzz: a string value with backslashes was written back to
// config.toml unescaped, and the file col-train says reproduces the run did not load.
TEST(ConfigsTest, StringsWithQuotesBackslashesAndControlCharactersLoadBackAsWritten) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("col_configs_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string first = (dir / "first.toml").string(), again = (dir / "again.toml").string();
  {
    std::ofstream f(first);
    f << "demos = \"a\\\"b\\\\c\\td\\u0001e\\u007F\"\n";
  }
  const std::string want = std::string("a\"b\\c\td\x01") + "e\x7f";
  TrainConfig c;
  std::string toml;
  ASSERT_TRUE(Load({"--config", first, "--out", "x"}, &c, &toml).ok());
  EXPECT_EQ(c.demos, want);
  {
    std::ofstream f(again);
    f << toml;
  }
  TrainConfig d;
  std::string toml_again;
  const Status s = Load({"--config", again, "--out", "x"}, &d, &toml_again);
  ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << toml;
  EXPECT_EQ(d.demos, want);
  EXPECT_EQ(toml_again, toml);
  std::filesystem::remove_all(dir);
}

TEST(ConfigsTest, VariantDefaultsYieldToExplicitValues) {
  TrainConfig c;
  ASSERT_TRUE(Load({"--variant", "ddpg", "--batch-size", "128", "--out", "x"}, &c).ok());
  EXPECT_EQ(c.learner.batch_size, 128);         // explicit wins
  EXPECT_FLOAT_EQ(c.learner.critic_lr, 1e-3f);  // the variant's default
  EXPECT_EQ(c.learner.pretrain_loss, PhaseLoss::kNone);
  TrainConfig d;
  ASSERT_TRUE(Load({"--out", "x"}, &d).ok());
  EXPECT_EQ(d.learner.variant, "col");
  EXPECT_EQ(d.learner.batch_size, 512);
  EXPECT_EQ(d.learner.pretrain_steps, 20000);
}

TEST(ConfigsTest, ResolvedTomlLoadsBackToTheSameConfig) {
  TrainConfig a;
  std::string toml;
  ASSERT_TRUE(Load({"--variant", "col-per", "--seed", "3", "--actor-hidden", "64", "64", "--noise",
                    "ou", "--out", "x"},
                   &a, &toml)
                  .ok());
  const auto path =
      std::filesystem::temp_directory_path() / ("resolved." + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << toml;
  TrainConfig b;
  std::string toml2;
  Status s = Load({"--config", path.string(), "--out", "x"}, &b, &toml2);
  std::filesystem::remove(path);
  ASSERT_TRUE(s.ok()) << s.ToString() << "\n" << toml;
  EXPECT_EQ(toml2, toml);
  EXPECT_EQ(b.seed, 3u);
  EXPECT_TRUE(b.learner.prioritized_replay);
  EXPECT_EQ(b.learner.actor_hidden, (std::vector<int>{64, 64}));
  EXPECT_EQ(b.noise, "ou");
}

TEST(ConfigsTest, BadKeysAndValuesNameTheField) {
  const auto path =
      std::filesystem::temp_directory_path() / ("bad." + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << "variant = \"col\"\nbatch_sise = 512\n";
  TrainConfig c;
  Status unknown = Load({"--config", path.string(), "--out", "x"}, &c);
  EXPECT_FALSE(unknown.ok());
  EXPECT_NE(unknown.message().find("batch_sise"), std::string::npos) << unknown.ToString();
  std::filesystem::remove(path);

  TrainConfig d;
  Status variant = Load({"--variant", "sac", "--out", "x"}, &d);
  EXPECT_EQ(variant.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(variant.message().find("sac"), std::string::npos);

  TrainConfig e;
  Status noise = Load({"--noise", "pink", "--out", "x"}, &e);
  EXPECT_NE(noise.message().find("noise"), std::string::npos) << noise.ToString();

  TrainConfig f;
  Status loss = Load({"--train-loss", "q_only", "--out", "x"}, &f);
  EXPECT_NE(loss.message().find("train_loss"), std::string::npos) << loss.ToString();

  TrainConfig g;
  Status out = Load({}, &g);
  EXPECT_NE(out.message().find("out"), std::string::npos) << out.ToString();
}

}  // namespace
}  // namespace col::learner
