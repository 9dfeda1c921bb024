// CLI11 flags for a ParticipantConfig, so every col process spells them the same:
//   --dds-profile-file FILE  --dds-profile NAME  --dds-domain N
// Call from main before parsing; the struct is filled by app.parse.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "idl/dds/participant.h"

namespace col::dds {

inline void AddParticipantFlags(CLI::App& app, ParticipantConfig* config) {
  app.add_option("--dds-profile-file", config->profile_file,
                 "Fast DDS XML profiles (default: $COL_DDS_PROFILE_FILE or deploy/fastdds/local.xml)");
  app.add_option("--dds-profile", config->profile,
                 "participant profile in that file: local (UDP loopback + SHM) or local-udp")
      ->capture_default_str();
  app.add_option("--dds-domain", config->domain_id,
                 "DDS domain 0..232 (default: $COL_DDS_DOMAIN or 0)")
      ->check(CLI::Range(-1, 232));
}

}  // namespace col::dds
