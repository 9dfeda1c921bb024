// LeaseDomainId: a DDS domain id that no other test process on this machine holds
// while this one lives. ctest runs tests in parallel (-j2), and two tests that
// picked the same domain at random matched each other's replays, learners and
// actors (a pilot's steps went to the other test's replay). A lease is an
// exclusive flock on /tmp/col-test-domains/N.lock; the kernel drops it when the
// process ends, however it ends, so nothing is left to clean. Shell and Python
// tests take the same locks (tests/deploy/domain_lease.sh, tests/python/conftest.py).
// Safe for concurrent use within a process.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

namespace col::dds::testing {

// Domains 10..232 (Fast DDS's default port mapping ends at 232); the ids below 10
// are left to tests that set a domain in their own network namespaces.
inline constexpr int kFirstLeasedDomain = 10;
inline constexpr int kLastLeasedDomain = 232;

// A domain id held by this process until it ends; aborts the test binary when all
// 223 are held (a runaway of leaked test processes, never a normal state).
inline int LeaseDomainId() {
  static std::mutex mu;
  static std::vector<int> held;  // lock fds, open for the process's lifetime
  std::lock_guard<std::mutex> lock(mu);
  const std::string dir = "/tmp/col-test-domains";
  ::mkdir(dir.c_str(), 01777);
  ::chmod(dir.c_str(), 01777);
  const int n = kLastLeasedDomain - kFirstLeasedDomain + 1;
  // Start where the pid points, so parallel processes rarely try the same ids.
  const int start =
      static_cast<int>((::getpid() * 7919L + static_cast<long>(held.size()) * 31) % n);
  for (int i = 0; i < n; ++i) {
    const int domain = kFirstLeasedDomain + (start + i) % n;
    const std::string path = dir + "/" + std::to_string(domain) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      held.push_back(fd);
      return domain;
    }
    ::close(fd);
  }
  std::fprintf(stderr, "LeaseDomainId: every DDS domain %d..%d is held by another process\n",
               kFirstLeasedDomain, kLastLeasedDomain);
  std::abort();
}

}  // namespace col::dds::testing
