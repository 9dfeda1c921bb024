// SetTomlConfig: --config files are parsed as strict TOML; what CLI11's INI reader let through
// (an unclosed array became 0, an unclosed quote part of the value) is a parse error that names
// the file, line and column.
#include "idl/base/toml_config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace col {
namespace {

class TomlConfigTest : public ::testing::Test {
 protected:
  TomlConfigTest() {
    SetTomlConfig(app_, "--config", "config");
    app_.allow_config_extras(CLI::config_extras_mode::error);
    app_.add_option("--env", env_);
    app_.add_option("--reward-scale,--reward_scale", reward_scale_);
    app_.add_option("--env-steps,--env_steps", env_steps_);
    app_.add_option("--hidden", hidden_);
    app_.add_flag("--plot", plot_);
    serve_ = app_.add_subcommand("serve", "a subcommand");
    serve_->add_option("--capacity", capacity_);
    path_ = std::filesystem::temp_directory_path() /
            ("toml_config_test." + std::to_string(::getpid()) + ".toml");
  }
  ~TomlConfigTest() override { std::filesystem::remove(path_); }

  // Parses `--config FILE` with `text` in FILE; returns the error message, "" when it parsed.
  std::string Parse(const std::string& text) {
    std::ofstream(path_) << text;
    try {
      app_.parse("--config " + path_.string());
    } catch (const CLI::ParseError& e) {
      EXPECT_NE(app_.exit(e, out_, err_), 0);
      return e.what();
    }
    return "";
  }

  CLI::App app_{"test"};
  CLI::App* serve_ = nullptr;
  std::ostringstream out_, err_;
  std::filesystem::path path_;
  std::string env_ = "default-env";
  double reward_scale_ = 1.0;
  int64_t env_steps_ = 0;
  std::vector<int> hidden_;
  bool plot_ = true;
  int capacity_ = 0;
};

TEST_F(TomlConfigTest, ReadsScalarsArraysBooleansAndComments) {
  EXPECT_EQ(Parse("# a comment\n"
                  "env = \"lunar-lander-continuous\"  # trailing comment\n"
                  "reward_scale = 0.01\n"
                  "env_steps = 300_000\n"
                  "hidden = [400,\n  300]\n"
                  "plot = false\n"),
            "");
  EXPECT_EQ(env_, "lunar-lander-continuous");
  EXPECT_DOUBLE_EQ(reward_scale_, 0.01);
  EXPECT_EQ(env_steps_, 300000);
  EXPECT_EQ(hidden_, (std::vector<int>{400, 300}));
  EXPECT_FALSE(plot_);
}

TEST_F(TomlConfigTest, ATableHoldsASubcommandsOptions) {
  EXPECT_EQ(Parse("env = \"quadrotor\"\n[serve]\ncapacity = 1000\n"), "");
  EXPECT_EQ(env_, "quadrotor");
  EXPECT_EQ(capacity_, 1000);
}

TEST_F(TomlConfigTest, AnUnclosedArrayIsAnErrorWithLineAndColumn) {
  // CLI11's INI reader took this as reward_scale = 0 and exited 0.
  const std::string error = Parse("env = \"x\"\nreward_scale = [0.01\n");
  EXPECT_NE(error.find(path_.string() + ":"), std::string::npos) << error;
  EXPECT_NE(error.find("not valid TOML"), std::string::npos) << error;
  EXPECT_DOUBLE_EQ(reward_scale_, 1.0);
}

TEST_F(TomlConfigTest, AnUnclosedQuoteIsAnError) {
  const std::string error = Parse("env = \"lunar-lander-continuous\n");
  EXPECT_NE(error.find(path_.string() + ":1:"), std::string::npos) << error;
  EXPECT_EQ(env_, "default-env");
}

TEST_F(TomlConfigTest, AnUnknownKeyAndAWrongTypeAreErrors) {
  EXPECT_NE(Parse("no_such_flag = 3\n"), "");
  EXPECT_NE(Parse("env_steps = \"many\"\n"), "");
}

TEST_F(TomlConfigTest, NestedTablesAndArraysOfArraysAreRefused) {
  EXPECT_NE(Parse("[serve.deeper]\ncapacity = 3\n").find("nested tables"), std::string::npos);
  EXPECT_NE(Parse("hidden = [[1, 2], [3]]\n").find("array of arrays"), std::string::npos);
  EXPECT_NE(Parse("env = { name = \"x\" }\n"), "");  // a table where a value belongs
}

TEST_F(TomlConfigTest, ADuplicateKeyIsAnError) {
  EXPECT_NE(Parse("env = \"a\"\nenv = \"b\"\n").find(":2:"), std::string::npos);
}

}  // namespace
}  // namespace col
