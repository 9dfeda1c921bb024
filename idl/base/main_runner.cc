#include "idl/base/main_runner.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <new>
#include <string>

namespace col {

int ExitCodeFor(const Status& status) {
  switch (status.code()) {
    case StatusCode::kOk:
      return kExitOk;
    case StatusCode::kInvalidArgument:
      return kExitUsage;
    case StatusCode::kCancelled:
      return kExitInterrupted;
    default:
      return kExitFailure;
  }
}

int ReportExit(std::string_view program, const Status& status) {
  if (!status.ok()) {
    std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(program.size()), program.data(),
                 status.message().c_str());
    std::fflush(stderr);
  }
  return ExitCodeFor(status);
}

Status FlagValueError(const Status& status) {
  if (status.code() != StatusCode::kNotFound) return status;
  return InvalidArgument(status.message());
}

int RunMain(std::string_view program, CLI::App& app, int argc, char** argv,
            const std::function<Status()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints help on stdout (code 0) and errors on stderr (non-zero codes).
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  // The last line of defence: a body that throws (std::filesystem, a huge allocation) still
  // ends with a message and an exit code, never an abort. Code should return a Status first.
  try {
    return ReportExit(program, body());
  } catch (const std::bad_alloc&) {
    return ReportExit(program, ResourceExhausted("out of memory (is a network, buffer or batch "
                                                 "size too large for this machine?)"));
  } catch (const std::exception& e) {
    return ReportExit(program, Internal(std::string("unexpected error: ") + e.what()));
  }
}

}  // namespace col
