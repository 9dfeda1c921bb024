// Supervisor: starts col's processes as children, each in its own process group
// with its output in a log file, watches them, restarts the ones marked
// restartable when they crash, and stops them in order. Signals go to a child's
// whole process group, so what a child started itself (e.g. the server a
// wrapper script spawns) stops with it. Not thread-safe: one owner (col-launch's
// main loop).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "idl/base/status.h"

namespace col::launch {

struct ChildSpec {
  std::string name;               // "col-replay", "col-actor-0", ...
  std::string binary;             // absolute path
  std::vector<std::string> args;  // without argv[0]
  std::string log_path;           // stdout and stderr go here (appended)
  // Restart when it dies by a signal or a non-zero exit, except exit 2 (its
  // arguments or config were refused) and a second failure in a row within
  // kFastFailure of its start: those would fail the same way again.
  bool restart_on_crash = false;
  int max_restarts = 5;
  // The arguments of a restart, when they differ from args (e.g. col-replay's
  // --restore); empty: args again.
  std::vector<std::string> restart_args = {};
};

class Supervisor {
 public:
  // `env` is added to every child's environment (e.g. COL_DDS_DOMAIN=17).
  explicit Supervisor(std::vector<std::string> env);
  ~Supervisor();  // kills what is still running
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  Status Start(const ChildSpec& spec);

  // A non-zero exit this soon after the start is a failure to start.
  static constexpr std::chrono::milliseconds kFastFailure{3000};

  // Reaps exited children, restarting crashed restartable ones. Returns the
  // names that exited for good since the last call, with their status.
  struct Exit {
    std::string name;
    int exit_code = 0;  // valid when signal == 0
    int signal = 0;     // killing signal, or 0
    // The child's last log line that is not a log record ("col-replay: FILE: no such
    // demonstration file", as RunMain prints a failure), or "".
    std::string last_error;
  };
  std::vector<Exit> Poll();

  // No child is restarted any more (the run is shutting down).
  void DisableRestarts();

  bool Running(const std::string& name) const;
  pid_t Pid(const std::string& name) const;
  int Restarts(const std::string& name) const;
  // Names of children still running.
  std::vector<std::string> RunningNames() const;

  // SIGTERM to the process group of each of `names` (in order, one at a time),
  // waiting up to `grace` for the child and everything left in its group, then
  // SIGKILL to the group. Children not named are left alone.
  void Stop(const std::vector<std::string>& names, std::chrono::milliseconds grace);

 private:
  struct Child {
    ChildSpec spec;
    pid_t pid = -1;
    int restarts = 0;
    bool running = false;
    std::chrono::steady_clock::time_point started;
    bool failed_fast = false;  // its previous run exited non-zero within kFastFailure
  };
  Status Spawn(Child& child);

  std::vector<std::string> env_;
  std::map<std::string, Child> children_;
};

}  // namespace col::launch
