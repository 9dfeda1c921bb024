// Which col/control messages a process obeys: the one rule every service uses.
//
// A process has an address: its role ("col-replay", "col-learner", "col-actor")
// or, when there are several of the role, "role/id" ("col-actor/3"; an
// evaluator is an actor with its id, "col-actor/1000"). A Control addresses the
// process when
//   - its target is "" (every process), the process's role, or its address, and
//   - it was not sent by the process itself: a process that broadcasts a command
//     (the learner's CONTROL_SHUTDOWN at the end of its budget) also reads
//     col/control, which is transient-local, and must not obey its own message.
// A target with a different id ("col-actor/4"), another role, or a longer name
// ("col-actor/3/x") does not address it.
//
//   for (const Control& k : commands) {
//     if (dds::IsShutdownFor(k, "col-replay")) stopping_ = true;
//   }
//
// Pure functions of their arguments: safe from any thread.
#pragma once

#include <string_view>

#include "idl/proto/control.pb.h"

namespace col::dds {

// The role part of an address: "col-actor" of "col-actor/3"; the address itself
// when it has no "/id".
std::string_view RoleOf(std::string_view address);

// True when `control` addresses the process at `self` (the rule above).
bool Addresses(const Control& control, std::string_view self);

// True when `control` is a CONTROL_SHUTDOWN that addresses `self`.
bool IsShutdownFor(const Control& control, std::string_view self);

}  // namespace col::dds
