// Helpers the integration tests share to run col binaries as child processes
// and to check what a run leaves behind: a ChildProcess (killed by pid if the
// test ends first), the shared-memory files of a DDS domain, the processes
// still naming a run folder, a small heuristic demonstration file, and the
// col-launch flags of a short run (ShortRunArgs) with the pid of a child it started.
// ChildProcess is not thread-safe (one owner); the free functions are stateless.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/expert.h"
#include "idl/base/status.h"
#include "idl/base/subprocess.h"
#include "idl/dds/shm_ports.h"

extern char** environ;

namespace col::integration {

// The ASan+UBSan build (COL_SANITIZED) runs about 10x slower: end-to-end tests
// give their runs smaller budgets there.
#ifdef COL_SANITIZED
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The decimal number right after `prefix` in `text` (searching from `from`), or -1.
inline long long NumberAfter(const std::string& text, const std::string& prefix, size_t from = 0,
                             size_t* end = nullptr) {
  const size_t at = text.find(prefix, from);
  if (at == std::string::npos) return -1;
  size_t i = at + prefix.size(), j = i;
  while (j < text.size() && text[j] >= '0' && text[j] <= '9') ++j;
  if (j == i) return -1;
  if (end) *end = j;
  return std::stoll(text.substr(i, j - i));
}

// The pid in the last "started NAME (pid N)" line of col-launch's log, or -1.
inline int LastPid(const std::string& launch_log, const std::string& name) {
  const std::string prefix = "started " + name + " (pid ";
  const size_t at = launch_log.rfind(prefix);
  return at == std::string::npos ? -1 : static_cast<int>(NumberAfter(launch_log, prefix, at));
}

// col-launch's flags for the short CoL run the fault tests share: LunarLander with
// dense reward (`config_dir`/col-lunar-dense.toml), `demos`, run folder `out`, DDS
// `domain`, an env-step `budget`; 100 pre-training updates, 500 transitions before
// the RL phase, batches of 64, 64x64 networks, 2 actors, no evaluator, no
// evaluations, a progress line every `progress_seconds`, no figure. Tests append
// flags the list does not hold.
inline std::vector<std::string> ShortRunArgs(const std::string& config_dir,
                                             const std::string& demos, const std::string& out,
                                             int domain, long long budget,
                                             int progress_seconds = 2) {
  return {"--config",
          config_dir + "/col-lunar-dense.toml",
          "--demos",
          demos,
          "--out",
          out,
          "--pretrain-steps",
          "100",
          "--env-steps",
          std::to_string(budget),
          "--eval-every",
          "1000000000",
          "--min-replay-size",
          "500",
          "--batch-size",
          "64",
          "--actor-hidden",
          "64",
          "64",
          "--critic-hidden",
          "64",
          "64",
          "--actors",
          "2",
          "--evaluators",
          "0",
          "--dds-domain",
          std::to_string(domain),
          "--progress-seconds",
          std::to_string(progress_seconds),
          "--no-plot"};
}

// Shared-memory files of one DDS domain, and removing the stale ones: the
// library's (idl/dds/shm_ports.h), which col-launch uses at start and --clean.
using dds::RemoveStaleShmPorts;
using dds::ShmFilesOfDomain;
inline std::vector<std::string> RemoveUnusedPortsOfDomain(int domain,
                                                          const std::set<std::string>& keep) {
  return RemoveStaleShmPorts(domain, keep);
}

// Processes whose command line names `needle` (a run folder).
inline std::vector<int> ProcessesMentioning(const std::string& needle) {
  std::vector<int> pids;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = ReadFile(e.path().string() + "/cmdline");
    for (char& ch : cmd) {
      if (ch == '\0') ch = ' ';
    }
    if (cmd.find(needle) != std::string::npos && std::stoi(name) != ::getpid()) {
      pids.push_back(std::stoi(name));
    }
  }
  return pids;
}

// A col binary as a child process with stdout and stderr in `log` and
// `extra_env` ("NAME=value") added to (or replacing in) this process's environment; sent SIGTERM
// (then SIGKILL after 60 s) by pid if it still runs when destroyed.
class ChildProcess {
 public:
  ChildProcess(const std::string& binary, const std::vector<std::string>& args,
               const std::string& log, const std::vector<std::string>& extra_env = {}) {
    std::vector<std::string> argv = {binary};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargs;
    for (const auto& a : argv) cargs.push_back(const_cast<char*>(a.c_str()));
    cargs.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
    // `extra_env` replaces inherited variables of the same name.
    std::vector<std::string> env_strings(extra_env.begin(), extra_env.end());
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string_view var(*e);
      const std::string_view name = var.substr(0, var.find('='));
      bool replaced = false;
      for (const std::string& x : extra_env) replaced |= x.starts_with(std::string(name) + "=");
      if (!replaced) env_strings.emplace_back(var);
    }
    std::vector<char*> envp;
    for (auto& e : env_strings) envp.push_back(e.data());
    envp.push_back(nullptr);
    if (posix_spawn(&pid_, cargs[0], &fa, nullptr, cargs.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~ChildProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      Wait(std::chrono::seconds(60));
      if (pid_ > 0) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
      }
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool running() {
    if (pid_ <= 0) return false;
    if (const std::optional<int> code = TryReap(pid_)) {
      pid_ = -1;
      exit_code_ = *code;
      return false;
    }
    return true;
  }
  // Waits up to `budget` for the exit; returns the exit code, or -1 if still running.
  int Wait(std::chrono::seconds budget) {
    if (pid_ > 0) {
      if (const std::optional<int> code =
              WaitForExit(pid_, budget, std::chrono::milliseconds(50))) {
        pid_ = -1;
        exit_code_ = *code;
      }
    }
    return pid_ > 0 ? -1 : exit_code_;
  }
  int pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int exit_code_ = -1;
};

// Writes `episodes` heuristic-expert LunarLander demonstrations (seeds 0, 1,
// ...) to `path`: enough expert data for a short run.
inline Status WriteHeuristicDemos(const std::string& path, int episodes) {
  COL_ASSIGN_OR_RETURN(auto env, envsim::MakeEnvironment("lunar-lander-continuous"));
  COL_ASSIGN_OR_RETURN(auto expert, envsim::MakeExpert("lunar-lander-continuous", "heuristic"));
  std::vector<DemoEpisode> recorded;
  for (uint64_t seed = 0; seed < static_cast<uint64_t>(episodes); ++seed) {
    COL_ASSIGN_OR_RETURN(DemoEpisode ep, envsim::RecordEpisode(*env, *expert, seed));
    recorded.push_back(std::move(ep));
  }
  DemoFileHeader header;
  *header.mutable_env() = env->spec().ToProto();
  header.set_source(DEMO_SOURCE_SCRIPTED);
  header.set_expert("heuristic");
  return envsim::WriteDemoFile(path, header, recorded);
}

}  // namespace col::integration
