// col-env: the environments from the command line. `list` the registry, `rollout`
// a policy over seeds to a CSV, `reset-info` dumps what reset drew (to compare with
// gym's reference), `bench` measures steps per second, `record` writes expert
// demonstrations, `inspect` summarises a demonstration file and `render` draws
// an episode to PNG or GIF. One file per subcommand (envsim/tools/*_command.cc);
// exit codes as idl/base/main_runner.h. This main sits in deploy/ because render
// can act with a trained policy (deploy/env/checkpoint_policy.h).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "deploy/env/checkpoint_policy.h"
#include "envsim/tools/command.h"
#include "idl/base/log.h"
#include "idl/base/main_runner.h"
#include "idl/base/status.h"

int main(int argc, char** argv) {
  using namespace col::envsim;
  CLI::App app{"col-env: environments, experts and demonstrations of col"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "log level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  std::string command_line;
  const std::vector<Command> commands = {AddListCommand(app),
                                         AddRolloutCommand(app),
                                         AddResetInfoCommand(app),
                                         AddBenchCommand(app),
                                         AddRecordCommand(app, &command_line),
                                         AddInspectCommand(app),
                                         AddRenderCommand(app, col::deploy::LoadCheckpointPolicy)};
  return col::RunMain("col-env", app, argc, argv, [&]() -> col::Status {
    COL_RETURN_IF_ERROR(col::SetupLogging("col-env", log_level));
    for (int i = 0; i < argc; ++i) {
      if (i > 0) command_line.push_back(' ');
      command_line.append(argv[i]);
    }
    for (const Command& c : commands) {
      if (c.app->parsed()) return c.run();
    }
    return col::InvalidArgument("no subcommand");  // require_subcommand(1) rules it out
  });
}
