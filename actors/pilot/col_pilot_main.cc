// col-pilot: a person at the controls of col. Subcommands: `record` (fly an
// environment in a window and write demonstrations; actors/pilot/record.h) and
// `intervene` (take over a live actor of a col-launch run;
// actors/pilot/intervene.h). See docs/pilot.md; exit codes as
// idl/base/main_runner.h.
#include <CLI/CLI.hpp>

#include "actors/pilot/intervene.h"
#include "actors/pilot/record.h"
#include "idl/base/log.h"
#include "idl/base/main_runner.h"
#include "idl/base/signals.h"

int main(int argc, char** argv) {
  CLI::App app{"col-pilot: watch and fly col's environments and actors"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, std::string("Log level: ") + col::LogLevelNames())
      ->capture_default_str();
  col::pilot::RecordConfig record;
  CLI::App* record_cmd = col::pilot::AddRecordCommand(app, &record);
  col::pilot::InterveneConfig intervene;
  CLI::App* intervene_cmd = col::pilot::AddInterveneCommand(app, &intervene);
  return col::RunMain("col-pilot", app, argc, argv, [&]() -> col::Status {
    COL_RETURN_IF_ERROR(col::SetupLogging("col-pilot", log_level));
    const std::atomic<bool>& stop = col::InstallStopSignals();
    if (record_cmd->parsed()) return col::pilot::RunRecord(record, stop);
    if (intervene_cmd->parsed()) return col::pilot::RunIntervene(intervene, stop);
    return col::InvalidArgument("no subcommand (see --help)");
  });
}
