#include "idl/dds/flags.h"

#include <CLI/CLI.hpp>

namespace col::dds {

void AddDdsFlags(CLI::App& app, ParticipantConfig* c) {
  app.add_option("--dds-profile", c->profile,
                 "Participant profile in the DDS profile file (local: loopback + shared memory; "
                 "local-udp: loopback UDP only; see docs/transport.md)")
      ->capture_default_str();
  app.add_option("--dds-domain", c->domain_id, "DDS domain 0..232 (-1: $COL_DDS_DOMAIN, else 0)")
      ->check(CLI::Range(-1, 232))
      ->capture_default_str();
  app.add_option("--dds-profile-file", c->profile_file,
                 "Fast DDS XML profile file (default: $COL_DDS_PROFILE_FILE, else "
                 "deploy/fastdds/local.xml)");
  app.add_option("--control-from", c->control_from,
                 "Obey col/control only from these participants (GUID prefixes as DDS prints "
                 "them; col-launch passes its own); none: from any")
      ->delimiter(',');
  app.add_option("--security", c->security_dir,
                 "DDS Security: this process's credentials folder (identity, permissions, "
                 "governance; deploy/security/make-credentials.sh, docs/security.md)");
}

}  // namespace col::dds
