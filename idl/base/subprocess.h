// Reaping child processes without blocking forever: the one wait loop that
// col's launchers, benchmarks and process tests share. Stateless functions,
// safe to call from any thread; but reap each child from one thread only (once
// reaped, its pid may belong to another process).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>

namespace col {

// The exit code of `pid` if it has ended (and is now reaped): its exit status,
// or 128 + the signal that killed it (the shell's convention); nullopt while it
// runs. `pid` must be a child of this process.
std::optional<int> TryReap(pid_t pid);

// Polls TryReap every `poll` until `pid` ends or `budget` has passed; nullopt
// when it still runs.
std::optional<int> WaitForExit(pid_t pid, std::chrono::milliseconds budget,
                               std::chrono::milliseconds poll = std::chrono::milliseconds(20));

}  // namespace col
