#include "idl/dds/shm_ports.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <string_view>
#include <system_error>

namespace col::dds {
namespace {

constexpr std::string_view kShmDir = "/dev/shm/";
constexpr std::string_view kPortPrefix = "fastrtps_port";

// The port number a Fast DDS shared-memory file is named after ("fastrtps_port7411",
// "fastrtps_port7411_el", "sem.fastrtps_port7411_mutex"), or -1.
long long PortOf(const std::string& name) {
  const size_t at = name.find(kPortPrefix);
  if (at == std::string::npos) return -1;
  size_t i = at + kPortPrefix.size(), j = i;
  long long port = 0;
  while (j < name.size() && name[j] >= '0' && name[j] <= '9' && j - i < 9) {
    port = port * 10 + (name[j] - '0');
    ++j;
  }
  return j == i ? -1 : port;
}

bool InDomain(long long port, int domain) {
  if (domain < 0) return true;
  const long long first = 7400 + 250LL * domain;
  return port >= first && port < first + 250;
}

// True if a live process holds `lock` (a port's "_el"/"_sl" listener lock file):
// its owner keeps an flock on it while the port is open.
bool LockHeld(const std::string& lock) {
  const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  ::close(fd);
  return held;
}

}  // namespace

std::vector<std::string> ShmFilesOfDomain(int domain) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(std::string(kShmDir), ec)) {
    const std::string name = e.path().filename().string();
    const long long port = PortOf(name);
    if (port >= 0 && InDomain(port, domain)) out.push_back(name);
  }
  return out;
}

std::vector<std::string> RemoveStaleShmPorts(int domain, const std::set<std::string>& keep) {
  std::vector<std::string> removed;
  for (const std::string& name : ShmFilesOfDomain(domain)) {
    // Only the port itself ("fastrtps_portN"), not its lock or "sem.*_mutex" files.
    if (keep.count(name) || !name.starts_with(kPortPrefix) ||
        name.find_first_not_of("0123456789", kPortPrefix.size()) != std::string::npos) {
      continue;
    }
    const std::string path = std::string(kShmDir) + name;
    if (LockHeld(path + "_el") || LockHeld(path + "_sl")) continue;
    for (const std::string& f :
         {path, path + "_el", path + "_sl", std::string(kShmDir) + "sem." + name + "_mutex"}) {
      std::error_code ec;
      std::filesystem::remove(f, ec);
    }
    removed.push_back(name);
  }
  return removed;
}

}  // namespace col::dds
