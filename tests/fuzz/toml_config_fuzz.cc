// libFuzzer target: the TOML config loader (idl/base/toml_config.h
// SetTomlConfig) as col-train uses it: the input is the --config file, parsed
// by a CLI::App carrying col-train's flags (learner/train/train_command.h
// TrainFlags) and one subcommand with an option, then resolved. A parse error
// must be a CLI::Error (RunMain's exit 2); a config that resolves is written
// back as TOML and must load and resolve again.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "learner/train/train_command.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

// Parses `--config path` into a fresh col-train app. Returns the resolved
// config as TOML, or "" when parsing or resolving refused the file.
std::string ParseAndResolve(const std::string& path) {
  CLI::App app("col-train (fuzz)");
  col::learner::TrainConfig config;
  col::learner::TrainFlags flags(&app, &config);
  int capacity = 0;
  app.add_subcommand("serve", "a subcommand with a table of its own")
      ->add_option("--capacity", capacity);
  try {
    app.parse("--config " + path);
  } catch (const CLI::Error&) {
    return "";
  }
  if (!flags.Resolve().ok()) return "";
  return flags.ToToml();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  col::fuzz::QuietLogging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static col::fuzz::FuzzFile file("config.toml");
  static col::fuzz::FuzzFile resolved("resolved.toml");
  const std::string toml = ParseAndResolve(file.Write(data, size));
  if (toml.empty()) return 0;
  if (ParseAndResolve(resolved.Write(toml)).empty()) std::abort();
  return 0;
}
