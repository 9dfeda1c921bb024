#include "idl/base/subprocess.h"

#include <sys/wait.h>

#include <thread>

namespace col {

std::optional<int> TryReap(pid_t pid) {
  int status = 0;
  if (pid <= 0 || ::waitpid(pid, &status, WNOHANG) != pid) return std::nullopt;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::optional<int> WaitForExit(pid_t pid, std::chrono::milliseconds budget,
                               std::chrono::milliseconds poll) {
  const auto until = std::chrono::steady_clock::now() + budget;
  for (;;) {
    if (std::optional<int> code = TryReap(pid)) return code;
    if (std::chrono::steady_clock::now() >= until) return std::nullopt;
    std::this_thread::sleep_for(poll);
  }
}

}  // namespace col
