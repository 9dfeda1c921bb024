#include "deploy/launch/discovery_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

extern char** environ;

namespace col::launch {
namespace {

namespace fs = std::filesystem;

// Server id of fast-discovery-server. Id 0 is the GUID prefix
// 44.53.00.5f.45.50.52.4f.53.49.4d.41 written in discovery-server.xml
// (COL_DS_ID in deploy/topology.env).
constexpr const char* kServerId = "0";

bool IsExecutable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

}  // namespace

Result<DiscoveryServerAddress> ParseDiscoveryServerAddress(const std::string& text) {
  DiscoveryServerAddress a;
  const size_t colon = text.find(':');
  a.address = text.substr(0, colon);
  if (colon != std::string::npos) {
    const std::string port = text.substr(colon + 1);
    char* end = nullptr;
    errno = 0;
    const long v = port.empty() ? -1 : std::strtol(port.c_str(), &end, 10);
    if (errno != 0 || end == nullptr || *end != '\0' || v < 1 || v > 65535) {
      return InvalidArgument("--discovery-server " + text + ": port '" + port +
                             "' is not a UDP port 1..65535");
    }
    a.port = static_cast<int>(v);
  }
  in_addr parsed{};
  if (::inet_pton(AF_INET, a.address.c_str(), &parsed) != 1) {
    return InvalidArgument("--discovery-server " + text + ": '" + a.address +
                           "' is not an IPv4 address (the server listens on one of this "
                           "host's addresses, e.g. 127.0.0.1 or 10.0.0.5)");
  }
  if (parsed.s_addr == htonl(INADDR_ANY)) {
    return InvalidArgument("--discovery-server " + text +
                           ": 0.0.0.0 is not an address clients can be pointed at; name the "
                           "address of the interface the other hosts reach");
  }
  return a;
}

Result<DiscoveryServerFiles> FindDiscoveryServerFiles(const std::string& bin_dir,
                                                      const std::string& source_dir) {
  DiscoveryServerFiles f;
  const char* path_env = std::getenv("PATH");
  std::string path = path_env != nullptr ? path_env : "/usr/bin:/bin";
  for (size_t start = 0; start <= path.size();) {
    const size_t end = std::min(path.find(':', start), path.size());
    const fs::path dir = path.substr(start, end - start);
    if (!dir.empty() && IsExecutable(dir / "fast-discovery-server")) {
      f.server_binary = (dir / "fast-discovery-server").string();
      break;
    }
    start = end + 1;
  }
  if (f.server_binary.empty()) {
    return NotFound("fast-discovery-server is not on PATH (Debian package fastdds-tools)");
  }
  std::vector<fs::path> candidates;
  if (const char* src = std::getenv("COL_SOURCE_DIR"); src != nullptr && *src != '\0') {
    candidates.push_back(fs::path(src) / "deploy/netns/dds-profile.sh");
  }
  candidates.push_back(fs::path(bin_dir) / "../share/col/netns/dds-profile.sh");
  if (!source_dir.empty())
    candidates.push_back(fs::path(source_dir) / "deploy/netns/dds-profile.sh");
  std::string searched;
  for (const fs::path& p : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      f.render_script = fs::weakly_canonical(p, ec).string();
      return f;
    }
    searched += (searched.empty() ? "" : ", ") + p.string();
  }
  return NotFound("deploy/netns/dds-profile.sh not found (set COL_SOURCE_DIR); searched " +
                  searched);
}

Status RenderDiscoveryServerProfile(const DiscoveryServerFiles& files,
                                    const DiscoveryServerAddress& server,
                                    const std::string& out_path) {
  std::vector<std::string> args = {"/bin/bash", files.render_script, "discovery-server",
                                   server.address, server.ToString()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    return Unavailable(std::string("cannot run ") + files.render_script + ": " + std::strerror(rc));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return FailedPrecondition(files.render_script + " discovery-server " + server.address + " " +
                              server.ToString() + " failed (its message is above)");
  }
  return Status::Ok();
}

ChildSpec DiscoveryServerChild(const DiscoveryServerFiles& files,
                               const DiscoveryServerAddress& server,
                               const std::string& profile_path, const std::string& log_path) {
  ChildSpec s;
  s.name = "discovery-server";
  s.binary = files.server_binary;
  s.args = {"-i", kServerId,
            "-l", server.address,
            "-p", std::to_string(server.port),
            "-x", "discovery-server-process@" + profile_path};
  s.log_path = log_path;
  s.restart_on_crash = true;
  s.max_restarts = 10;
  return s;
}

}  // namespace col::launch
