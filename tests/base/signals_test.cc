// InstallStopSignals: SIGTERM, however often it comes, only asks for the orderly
// stop (col-launch's children get one per dying thread of a killed col-launch);
// Ctrl-C twice exits at once with 130. Each case in a forked child.
#include "idl/base/signals.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace col {
namespace {

// Runs `body` in a forked child and returns its exit status (or 1000 + signal).
template <typename F>
int InChild(F body) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(body());
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
}

TEST(StopSignalsTest, RepeatedSigtermOnlyAsksForTheStop) {
  EXPECT_EQ(InChild([] {
              const std::atomic<bool>& stop = InstallStopSignals();
              for (int i = 0; i < 3; ++i) ::raise(SIGTERM);
              return stop.load() && StopSignal() == SIGTERM ? 7 : 1;
            }),
            7);
}

TEST(StopSignalsTest, CtrlCTwiceExitsAtOnce) {
  EXPECT_EQ(InChild([] {
              const std::atomic<bool>& stop = InstallStopSignals();
              ::raise(SIGINT);
              if (!stop.load()) return 1;
              ::raise(SIGINT);
              return 2;  // not reached: the second SIGINT exits with 130
            }),
            130);
}

}  // namespace
}  // namespace col
