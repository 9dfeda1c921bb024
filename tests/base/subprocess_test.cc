#include "idl/base/subprocess.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>

namespace col {
namespace {

using std::chrono::milliseconds;

// A child that exits with `code` after `delay_ms`, or waits to be killed (code < 0).
pid_t Child(int code, int delay_ms) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (code < 0) {
      for (;;) ::pause();
    }
    ::usleep(static_cast<useconds_t>(delay_ms) * 1000);
    ::_exit(code);
  }
  return pid;
}

TEST(SubprocessTest, WaitForExitReturnsTheExitCode) {
  const pid_t pid = Child(7, 50);
  ASSERT_GT(pid, 0);
  EXPECT_EQ(WaitForExit(pid, milliseconds(10000)), std::optional<int>(7));
  // Reaped: nothing left to wait for.
  EXPECT_EQ(TryReap(pid), std::nullopt);
}

TEST(SubprocessTest, StillRunningIsNulloptAndASignalIs128PlusIt) {
  const pid_t pid = Child(-1, 0);
  ASSERT_GT(pid, 0);
  EXPECT_EQ(TryReap(pid), std::nullopt);
  EXPECT_EQ(WaitForExit(pid, milliseconds(60)), std::nullopt);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  EXPECT_EQ(WaitForExit(pid, milliseconds(10000)), std::optional<int>(128 + SIGKILL));
}

TEST(SubprocessTest, NoPidIsNeverRunning) { EXPECT_EQ(TryReap(-1), std::nullopt); }

}  // namespace
}  // namespace col
