// col-env's subcommands: each lives in its own file (list_command.cc,
// rollout_command.cc, ...) and is one Add*Command function that registers the
// subcommand and its flags on the top-level CLI11 app and returns the function
// that runs it with the parsed flags. col_env_main.cc runs the one that parsed.
// Also here: the flag parsing and output helpers two subcommands share.
//
// Not thread-safe: built and run by main() on one thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "envsim/degraded_expert.h"
#include "envsim/expert.h"
#include "idl/base/status.h"
#include "idl/core/environment_spec.h"

namespace CLI {
class App;
}  // namespace CLI

namespace col {
class Policy;
}  // namespace col

namespace col::envsim {

// A registered subcommand. `run` reads the option struct the flags were bound to,
// so call it only after the app parsed.
struct Command {
  CLI::App* app = nullptr;      // the CLI11 subcommand (app->parsed() after parsing)
  std::function<Status()> run;  // runs the subcommand; errors as Status (see main_runner.h)
};

Command AddListCommand(CLI::App& app);
Command AddRolloutCommand(CLI::App& app);
Command AddResetInfoCommand(CLI::App& app);
Command AddBenchCommand(CLI::App& app);
// `command_line` (the whole argv, set before run) is stored in the file's header note.
Command AddRecordCommand(CLI::App& app, const std::string* command_line);
Command AddInspectCommand(CLI::App& app);

// Loads the actor network of a training run folder (RUN_DIR/checkpoints/learner.ckpt)
// as a policy for `spec`. Given to render by the binary's main, which may see the
// learner's network library (envsim may not).
using CheckpointPolicyLoader = std::function<Result<std::unique_ptr<Policy>>(
    const std::string& run_dir, const EnvironmentSpec& spec)>;
Command AddRenderCommand(CLI::App& app, CheckpointPolicyLoader load_checkpoint);

// The policies col-env runs that are not learned: "heuristic" (the env's scripted
// expert), "random" (numpy.random.RandomState(seed) uniform actions, as gym's
// reference), "zero" and "constant:A,B", degraded by `quality`. InvalidArgument
// names the --policy value that is wrong.
Result<std::unique_ptr<Expert>> MakeScriptedPolicy(const std::string& name,
                                                   const EnvironmentSpec& spec,
                                                   const ExpertQuality& quality);

// Parses "0-199" / "3" / "0-9,20-29" into a seed list (InvalidArgument naming --seeds).
Result<std::vector<uint64_t>> ParseSeeds(const std::string& text);

// --noise and --sluggish, bound onto `q`.
void AddQualityFlags(CLI::App* cmd, ExpertQuality* q);

// Creates the folders above an output file, as the other col tools do for
// their --out folders; a file name without folders needs nothing.
Status CreateParentDirs(const std::string& path);

}  // namespace col::envsim
