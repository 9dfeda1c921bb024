// Fast DDS's shared-memory transport leaves files behind in /dev/shm when a
// participant dies without closing (SIGKILL): its own ports, and the ports of
// peers it wrote to once those peers have ended. `fastdds shm clean` removes
// only ports that still have a lock file, so these stay until the next boot.
// col-launch removes the stale ports of its domain at start, and `col-launch
// --clean` those of one domain or of all. A port is stale when no live
// process holds its listener lock: a running participant's ports are never
// touched, whatever run it belongs to. Free functions over the filesystem.
#pragma once

#include <set>
#include <string>
#include <vector>

namespace col::dds {

// Names (in /dev/shm) of the shared-memory files of DDS `domain`: Fast DDS
// names them after the port, and a domain owns ports 7400 + 250 * domain ..
// + 249. A negative domain means every domain.
std::vector<std::string> ShmFilesOfDomain(int domain);

// Removes the ports of `domain` (negative: of every domain) that no live
// process holds, except those named in `keep`, with their lock and mutex
// files; returns the ports removed.
std::vector<std::string> RemoveStaleShmPorts(int domain, const std::set<std::string>& keep = {});

}  // namespace col::dds
