// PeerProcess: a helper binary the DDS tests start (posix_spawn), talk to over
// its stdin/stdout, and always end and reap by PID. Also shared-memory cleanup
// (each test's domain id comes from tests/dds/domain_lease.h). One owner; not
// thread-safe.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tests/dds/domain_lease.h"

extern char** environ;

namespace col::dds::testing {

class PeerProcess {
 public:
  // Starts argv[0] with argv; nullptr when spawning failed.
  static std::unique_ptr<PeerProcess> Start(const std::vector<std::string>& argv) {
    int in_pipe[2];
    int out_pipe[2];
    if (pipe(in_pipe) != 0) return nullptr;
    if (pipe(out_pipe) != 0) {
      close(in_pipe[0]);
      close(in_pipe[1]);
      return nullptr;
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in_pipe[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, in_pipe[1]);
    posix_spawn_file_actions_addclose(&actions, out_pipe[0]);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(in_pipe[0]);
    close(out_pipe[1]);
    if (rc != 0) {
      close(in_pipe[1]);
      close(out_pipe[0]);
      return nullptr;
    }
    return std::unique_ptr<PeerProcess>(new PeerProcess(pid, in_pipe[1], out_pipe[0]));
  }

  // Ends the process if it still runs (SIGKILL to its PID) and reaps it.
  ~PeerProcess() {
    CloseStdin();
    if (!reaped_) {
      kill(pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
    if (out_fd_ >= 0) close(out_fd_);
  }
  PeerProcess(const PeerProcess&) = delete;
  PeerProcess& operator=(const PeerProcess&) = delete;

  pid_t pid() const { return pid_; }

  // The next line the peer printed, or nullopt on timeout or end of output.
  std::optional<std::string> ReadLine(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (auto nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !ReadSome(static_cast<int>(left.count()))) return std::nullopt;
    }
  }

  void CloseStdin() {
    if (in_fd_ >= 0) close(in_fd_);
    in_fd_ = -1;
  }

  // Waits for the peer to exit: its exit code, or -1 when it did not exit in
  // time (it is then killed) or died from a signal.
  int Wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!reaped_) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        reaped_ = true;
        exit_code_ = -1;
        break;
      }
      ReadSome(10);  // keep the stdout pipe drained
    }
    return exit_code_;
  }

  // Everything printed so far that ReadLine has not returned.
  const std::string& pending_output() const { return buffer_; }

 private:
  PeerProcess(pid_t pid, int in_fd, int out_fd) : pid_(pid), in_fd_(in_fd), out_fd_(out_fd) {}

  bool ReadSome(int timeout_ms) {
    if (out_fd_ < 0) return false;
    pollfd p{out_fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return true;  // nothing yet (or EINTR): keep waiting
    char buf[4096];
    const ssize_t n = read(out_fd_, buf, sizeof(buf));
    if (n <= 0) {
      close(out_fd_);
      out_fd_ = -1;
      return false;
    }
    buffer_.append(buf, static_cast<size_t>(n));
    return true;
  }

  const pid_t pid_;
  int in_fd_;
  int out_fd_;
  bool reaped_ = false;
  int exit_code_ = -1;
  std::string buffer_;
};

// Removes Fast DDS shared-memory files that no live process holds (segments and
// ports of the processes a test started and ended). Files in use by others stay.
inline void CleanSharedMemory() {
  if (std::system("fastdds shm clean >/dev/null 2>&1") != 0) {
    // The tool is missing or failed; nothing else can tell used from unused files.
  }
}

}  // namespace col::dds::testing
