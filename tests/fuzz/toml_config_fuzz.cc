// libFuzzer target: the TOML config loader (idl/base/toml_config.h
// SetTomlConfig) as col-train uses it: the input is the --config file, parsed
// by a CLI::App carrying col-train's flags (learner/train/train_command.h
// TrainFlags) and one subcommand with an option, then resolved. A parse error
// must be a CLI::Error (RunMain's exit 2); a config that resolves is written
// back as TOML and must load and resolve again (on fresh apps, as col-train runs).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "learner/train/train_command.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

// col-train's flags on one CLI::App, as RunMain builds them.
struct TrainApp {
  TrainApp() : flags(&app, &config) {
    app.add_subcommand("serve", "a subcommand with a table of its own")
        ->add_option("--capacity", capacity);
  }
  // Parses `--config path`. Returns the resolved config as TOML, or "" when
  // parsing or resolving refused the file.
  std::string ParseAndResolve(const std::string& path) {
    try {
      // As a person runs it: the config file and a run folder (the one key it needs).
      app.parse("--config " + path + " --out " + path + ".run");
    } catch (const CLI::Error&) {
      return "";
    }
    if (!flags.Resolve().ok()) return "";
    return flags.ToToml();
  }

  CLI::App app{"col-train (fuzz)"};
  col::learner::TrainConfig config;
  col::learner::TrainFlags flags;
  int capacity = 0;
};

// The same app parses every input: building col-train's ~80 options per input
// was most of the cost (63 exec/s under ASan). Before each parse the bound
// values go back to their defaults and CLI11 forgets the last parse, so a file
// resolves as it does on a fresh app; the one verdict that aborts is confirmed
// on fresh apps first, so the target fails exactly where the per-input build did.
// Until session 10 the harness gave no --out, so every config was refused at
// Resolve ("out: a run folder is required") and the round trip never ran.
std::string ReusedParseAndResolve(TrainApp& reused, const std::string& path) {
  reused.config = col::learner::TrainConfig();
  reused.capacity = 0;
  reused.app.clear();
  return reused.ParseAndResolve(path);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  col::fuzz::QuietLogging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static col::fuzz::FuzzFile file("config.toml");
  static col::fuzz::FuzzFile resolved("resolved.toml");
  static TrainApp* reused = new TrainApp();  // for the process's lifetime
  const std::string& path = file.Write(data, size);
  static uint64_t inputs = 0;
  const std::string toml = ReusedParseAndResolve(*reused, path);
  // Every 64th input also goes through a fresh app, and the verdicts must agree:
  // the reuse itself is checked as the fuzzer goes.
  if (++inputs % 64 == 0 && TrainApp().ParseAndResolve(path) != toml) std::abort();
  if (toml.empty()) return 0;
  if (!ReusedParseAndResolve(*reused, resolved.Write(toml)).empty()) return 0;
  // The round trip failed: the verdict of fresh apps, as col-train builds them, decides.
  const std::string fresh = TrainApp().ParseAndResolve(path);
  if (fresh.empty()) return 0;
  if (TrainApp().ParseAndResolve(resolved.Write(fresh)).empty()) std::abort();
  return 0;
}
