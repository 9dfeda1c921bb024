// Orderly shutdown on SIGINT and SIGTERM: the handler only sets a flag that the
// process's loops poll (the one process-wide state col keeps, because a signal
// handler can reach nothing else). Safe to read from any thread.
#pragma once

#include <atomic>

namespace col {

// Installs the handlers (idempotent) and returns the flag they set. A second
// SIGINT while the flag is already set (Ctrl-C twice) exits at once with status
// 130; SIGTERM only ever asks for the orderly stop, however often it comes: a
// child of col-launch gets one per thread of col-launch that dies when
// col-launch is killed (PR_SET_PDEATHSIG fires on every reparenting), and must
// still write its final checkpoint.
const std::atomic<bool>& InstallStopSignals();

// The signal that set the flag (0 if none).
int StopSignal();

}  // namespace col
