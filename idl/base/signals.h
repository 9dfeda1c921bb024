// Orderly shutdown on SIGINT and SIGTERM: the handler only sets a flag that the
// process's loops poll (the one process-wide state col keeps, because a signal
// handler can reach nothing else). Safe to read from any thread.
#pragma once

#include <atomic>

namespace col {

// Installs the handlers (idempotent) and returns the flag they set. A second
// signal while the flag is already set exits at once with status 130.
const std::atomic<bool>& InstallStopSignals();

// The signal that set the flag (0 if none).
int StopSignal();

}  // namespace col
