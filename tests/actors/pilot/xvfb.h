// A headless X display for the pilot's tests: Xvfb on a display number it picks
// itself (-displayfd), started by the test and stopped by it, by pid. Not
// thread-safe: one owner.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "idl/base/subprocess.h"

namespace col::pilot {

class Xvfb {
 public:
  Xvfb() {
    int fds[2];
    if (::pipe(fds) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 3);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    const char* argv[] = {"Xvfb",        "-displayfd", "3",   "-screen",  "0",
                          "1024x768x24", "-nolisten",  "tcp", "-noreset", nullptr};
    if (posix_spawnp(&pid_, "Xvfb", &fa, nullptr, const_cast<char**>(argv), environ) != 0)
      pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[1]);
    // Xvfb writes the display number and a newline once it accepts clients.
    std::string number;
    char c;
    while (pid_ > 0 && ::read(fds[0], &c, 1) == 1 && c != '\n') number.push_back(c);
    ::close(fds[0]);
    if (!number.empty()) display_ = ":" + number;
  }
  ~Xvfb() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    if (!WaitForExit(pid_, std::chrono::seconds(10))) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Xvfb(const Xvfb&) = delete;
  Xvfb& operator=(const Xvfb&) = delete;

  // ":N", or "" when Xvfb did not start.
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

// The environment of a col-pilot child on `display`. Under the sanitizers its
// LeakSanitizer is off: at SDL_Quit, SDL2 unloads a module it loaded that keeps
// 240 bytes for the process's lifetime, and a leak whose frames lie in an
// unloaded module (<unknown module>) cannot be named by any suppression
// (tests/lsan.supp). ASan's memory-error checks stay on. pilot_test itself
// turns LeakSanitizer off for the same reason (record_gamepad_test.cc).
inline std::vector<std::string> PilotEnv(const std::string& display) {
  std::vector<std::string> env = {"DISPLAY=" + display};
#ifdef COL_SANITIZED
  env.push_back("ASAN_OPTIONS=detect_leaks=0:abort_on_error=1");
#endif
  return env;
}

}  // namespace col::pilot
