// The Discovery Server col-launch can start for a topology (--discovery-server
// ADDR[:PORT]): the fast-discovery-server binary of fastdds-tools, with the UDP-only
// server profile of deploy/fastdds/discovery-server.xml, and that file rendered by
// deploy/netns/dds-profile.sh so that every col process is its client. Free
// functions, no state: safe from any thread.
#pragma once

#include <string>

#include "deploy/launch/supervisor.h"
#include "idl/base/status.h"

namespace col::launch {

struct DiscoveryServerAddress {
  std::string address;  // IPv4 address the server listens on (one of this host's)
  int port = 11811;     // UDP port
  std::string ToString() const { return address + ":" + std::to_string(port); }
};

// "10.0.0.5" or "10.0.0.5:11811"; InvalidArgument for anything else (host names
// too: the server binds an address, so it must be one of this host's).
Result<DiscoveryServerAddress> ParseDiscoveryServerAddress(const std::string& text);

// Where col-launch finds the server and the renderer.
struct DiscoveryServerFiles {
  std::string server_binary;  // fast-discovery-server, from $PATH
  std::string render_script;  // deploy/netns/dds-profile.sh (or share/col/netns/ installed)
};

// Looks up fast-discovery-server on $PATH (not the `fastdds discovery` Python
// wrapper: it runs the server as a second process, which PR_SET_PDEATHSIG would
// not reach if col-launch died) and dds-profile.sh under $COL_SOURCE_DIR, next to
// `bin_dir` (../share/col/netns) or in `source_dir`. NotFound names what is missing.
Result<DiscoveryServerFiles> FindDiscoveryServerFiles(const std::string& bin_dir,
                                                      const std::string& source_dir);

// Writes the discovery-server profile for a server at `server` to `out_path`, with
// the server's own address as the host's allow-listed interface (the server runs
// here, so its address is one of this host's).
Status RenderDiscoveryServerProfile(const DiscoveryServerFiles& files,
                                    const DiscoveryServerAddress& server,
                                    const std::string& out_path);

// The supervised child: fast-discovery-server -i 0 -l ADDR -p PORT
// -x discovery-server-process@PROFILE, restarted if it crashes (clients find it
// again: they ping the server every 250 ms until matched).
ChildSpec DiscoveryServerChild(const DiscoveryServerFiles& files,
                               const DiscoveryServerAddress& server,
                               const std::string& profile_path, const std::string& log_path);

}  // namespace col::launch
