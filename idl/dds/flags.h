// The DDS flags every col process takes (--dds-profile, --dds-domain,
// --dds-profile-file), bound onto a ParticipantConfig, so they read the same
// everywhere.
#pragma once

#include "idl/dds/participant.h"

namespace CLI {
class App;
}

namespace col::dds {

void AddDdsFlags(CLI::App& app, ParticipantConfig* config);

}  // namespace col::dds
