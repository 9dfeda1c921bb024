// The DDS flags every col process takes (--dds-profile, --dds-domain,
// --dds-profile-file, --control-from, --security), bound onto a ParticipantConfig, so they read the
// same everywhere. Not thread-safe: call from main, which owns the CLI::App and the config, before
// parsing.
#pragma once

#include "idl/dds/participant.h"

namespace CLI {
class App;
}

namespace col::dds {

// Adds the flags to `app`, each bound to its field of `config` (which must
// outlive the parse) and showing that field's current value as its default.
void AddDdsFlags(CLI::App& app, ParticipantConfig* config);

}  // namespace col::dds
