#include "deploy/launch/supervisor.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <thread>

#include "idl/base/main_runner.h"

extern char** environ;

namespace col::launch {
namespace {

// The last line of the log at `path` that is not a log record (spdlog's start
// with '['): what RunMain printed as the child's failure. "" when there is none.
std::string LastErrorLine(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  // A failure is printed last: the log's tail is enough.
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(std::max<std::streamoff>(0, size - 8192));
  std::string line, last;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty() && line[0] != '[' && line[0] != ' ') last = line;
  }
  return last;
}

}  // namespace

Supervisor::Supervisor(std::vector<std::string> env) : env_(std::move(env)) {}

Supervisor::~Supervisor() {
  std::vector<std::string> names = RunningNames();
  if (!names.empty()) Stop(names, std::chrono::milliseconds(3000));
}

Status Supervisor::Start(const ChildSpec& spec) {
  if (children_.count(spec.name)) return InvalidArgument("child " + spec.name + " exists already");
  Child c;
  c.spec = spec;
  COL_RETURN_IF_ERROR(Spawn(c));
  children_.emplace(spec.name, std::move(c));
  return Status::Ok();
}

Status Supervisor::Spawn(Child& c) {
  const int log = ::open(c.spec.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) {
    return Unavailable("cannot open log " + c.spec.log_path + ": " + std::strerror(errno));
  }
  // Build argv and envp before fork: the child only calls async-signal-safe functions.
  std::vector<std::string> args;
  args.push_back(c.spec.binary);
  const std::vector<std::string>& own =
      c.restarts > 0 && !c.spec.restart_args.empty() ? c.spec.restart_args : c.spec.args;
  args.insert(args.end(), own.begin(), own.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) env_strings.emplace_back(*e);
  env_strings.insert(env_strings.end(), env_.begin(), env_.end());
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log);
    return Unavailable(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::setpgid(0, 0);                     // Ctrl-C reaches col-launch only; it forwards in order
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // no orphans if col-launch itself is killed
    if (::getppid() != parent) ::_exit(127);
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(log);
  // Also here, not only in the child: Stop() may signal the group before the
  // child has run its own setpgid. EACCES once the child has exec'd is fine.
  ::setpgid(pid, pid);
  c.pid = pid;
  c.running = true;
  c.started = std::chrono::steady_clock::now();
  spdlog::info("started {} (pid {}), log {}", c.spec.name, pid, c.spec.log_path);
  return Status::Ok();
}

std::vector<Supervisor::Exit> Supervisor::Poll() {
  std::vector<Exit> out;
  for (auto& [name, c] : children_) {
    if (!c.running) continue;
    int status = 0;
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r != c.pid) continue;
    c.running = false;
    // Whatever the child started in its group and left behind goes with it.
    ::kill(-c.pid, SIGTERM);
    Exit e;
    e.name = name;
    if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
    if (WIFEXITED(status)) e.exit_code = WEXITSTATUS(status);
    const bool crashed = e.signal != 0 || e.exit_code != 0;
    const bool fast = e.signal == 0 && e.exit_code != 0 &&
                      std::chrono::steady_clock::now() - c.started < kFastFailure;
    const bool hopeless = e.exit_code == kExitUsage || (fast && c.failed_fast);
    c.failed_fast = fast;
    if (crashed && c.spec.restart_on_crash && hopeless) {
      spdlog::error("{} (pid {}) exited with {}{}: not restarting, it would fail the same way",
                    name, c.pid, e.exit_code,
                    e.exit_code == kExitUsage
                        ? std::string(" (its arguments or config were refused)")
                        : fmt::format(", again within {} ms of its start", kFastFailure.count()));
    } else if (crashed && c.spec.restart_on_crash && c.restarts < c.spec.max_restarts) {
      ++c.restarts;
      spdlog::warn("{} (pid {}) {} {}: restarting ({} of {})", name, c.pid,
                   e.signal ? "killed by signal" : "exited with", e.signal ? e.signal : e.exit_code,
                   c.restarts, c.spec.max_restarts);
      Status s = Spawn(c);
      if (s.ok()) continue;
      spdlog::error("restart of {} failed: {}", name, s.ToString());
    }
    if (crashed) e.last_error = LastErrorLine(c.spec.log_path);
    out.push_back(e);
  }
  return out;
}

void Supervisor::DisableRestarts() {
  for (auto& [name, c] : children_) c.spec.restart_on_crash = false;
}

bool Supervisor::Running(const std::string& name) const {
  auto it = children_.find(name);
  return it != children_.end() && it->second.running;
}

pid_t Supervisor::Pid(const std::string& name) const {
  auto it = children_.find(name);
  return it == children_.end() ? -1 : it->second.pid;
}

int Supervisor::Restarts(const std::string& name) const {
  auto it = children_.find(name);
  return it == children_.end() ? 0 : it->second.restarts;
}

std::vector<std::string> Supervisor::RunningNames() const {
  std::vector<std::string> out;
  for (const auto& [name, c] : children_) {
    if (c.running) out.push_back(name);
  }
  return out;
}

void Supervisor::Stop(const std::vector<std::string>& names, std::chrono::milliseconds grace) {
  for (const std::string& name : names) {
    auto it = children_.find(name);
    if (it == children_.end() || !it->second.running) continue;
    Child& c = it->second;
    c.spec.restart_on_crash = false;
    // The group id is the child's pid (Spawn). It cannot be handed to another
    // process while any member of the group lives, so signalling -pid after the
    // child itself was reaped still reaches only what the child left behind.
    const pid_t group = c.pid;
    ::kill(-group, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + grace;
    int status = 0;
    bool reaped = false;
    while (true) {
      if (!reaped && ::waitpid(c.pid, &status, WNOHANG) == c.pid) reaped = true;
      if (reaped && ::kill(-group, 0) != 0) break;  // the child and its whole group are gone
      if (std::chrono::steady_clock::now() >= deadline) {
        spdlog::warn("{} (pid {}) did not stop within {} ms: SIGKILL to its process group", name,
                     c.pid, grace.count());
        ::kill(-group, SIGKILL);
        if (!reaped) ::waitpid(c.pid, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    c.running = false;
  }
}

}  // namespace col::launch
