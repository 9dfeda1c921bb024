// RunMain: the one main() of every col binary. It parses the command line with
// CLI11, runs the body and turns its Status into the process's exit code by one
// convention, decided by the status code alone (never by the message text):
//
//   0    done: --help, or the body returned ok
//   2    usage or config error: CLI11 refused the command line (unknown flag,
//        failed check, missing required option, unreadable --config file), or
//        the body returned kInvalidArgument (a flag or config value that is wrong)
//   130  interrupted: the body returned kCancelled because SIGINT/SIGTERM stopped
//        it before it was done (it has written its checkpoint; `--resume` goes on),
//        as a shell reports 128 + SIGINT
//   1    runtime failure: any other code (a file that cannot be read or written,
//        a corrupt checkpoint, DDS setup, a child process that failed, ...)
//
// A name or path given by a flag that names nothing (an unknown environment, a
// --bin-dir without the binaries) is a usage error: the body reports it as
// kInvalidArgument, or passes the lookup's kNotFound through FlagValueError at
// the call site, where it knows the name came from a flag. A missing input file
// stays kNotFound, a runtime failure (1).
//
// On a failure RunMain prints "program: message" on stderr; CLI11's own errors
// are printed by CLI11 (its message and "Run with --help for more information").
//
// Usage (col-env, col-replay and col-launch do this; col-train, col-learner and
// col-actor do the same):
//
//   int main(int argc, char** argv) {
//     CLI::App app{"col-learner: ..."};
//     col::learner::TrainConfig train;
//     col::learner::TrainFlags flags(&app, &train);   // bind flags onto config structs
//     return col::RunMain("col-learner", app, argc, argv, [&]() -> col::Status {
//       COL_RETURN_IF_ERROR(col::SetupLogging("col-learner", flags.log_level()));
//       COL_RETURN_IF_ERROR(flags.Resolve());          // kInvalidArgument: exit 2
//       const std::atomic<bool>& stop = col::InstallStopSignals();
//       return RunLearner(config, flags.ToToml(), stop);  // kCancelled: 130, others: 1
//     });
//   }
//
// Do not print the error in the body as well (RunMain does), and do not call
// exit(): return the Status. Subcommands register on `app` before RunMain; the
// body asks `sub->parsed()` which one ran.
//
// Thread-safety: RunMain runs on the main thread, once per process; ExitCodeFor
// and FlagValueError are pure functions, safe from any thread.
#pragma once

#include <functional>
#include <string_view>

#include "idl/base/status.h"

namespace CLI {
class App;
}  // namespace CLI

namespace col {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInterrupted = 130;

// The exit code of a body that returned `status` (the table above).
int ExitCodeFor(const Status& status);

// Prints "program: message" on stderr when `status` is not ok; returns ExitCodeFor(status).
int ReportExit(std::string_view program, const Status& status);

// For a lookup of a name a flag gave (MakeEnvironment(flag), MakeExpert(...)):
// kNotFound becomes kInvalidArgument with the same message, so the binary exits 2.
// Every other status is returned unchanged.
Status FlagValueError(const Status& status);
template <typename T>
Result<T> FlagValueError(Result<T> result) {
  if (result.ok()) return result;
  return FlagValueError(result.status());
}

// Parses argv into `app` (CLI11: --help prints and returns 0, a parse error
// prints CLI11's message and returns 2), then runs `body` and returns
// ReportExit(program, body()).
int RunMain(std::string_view program, CLI::App& app, int argc, char** argv,
            const std::function<Status()>& body);

}  // namespace col
