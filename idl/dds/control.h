// Which col/control messages a process obeys: the one rule every service uses.
//
// A process has an address: its role ("col-replay", "col-learner", "col-actor")
// or, when there are several of the role, "role/id" ("col-actor/3"; an
// evaluator is an actor with its id, "col-actor/1000"). A Control addresses the
// process when
//   - its target is "" (every process), the process's role, or its address, and
//   - it was not sent by the process itself: a process that broadcasts a command
//     (the learner's CONTROL_SHUTDOWN at the end of its budget) also reads
//     col/control, which is transient-local, and must not obey its own message,
//   - and it was written by a trusted participant: when `trusted` lists GUID
//     prefixes (ParticipantConfig::control_from; col-launch passes its own to
//     every child), the writer's participant must be one of them. A stranger on
//     the domain then cannot stop the run; with DDS Security the prefix is bound
//     to the writer's certificate. An empty list trusts every writer.
// A target with a different id ("col-actor/4"), another role, or a longer name
// ("col-actor/3/x") does not address it.
//
//   COL_ASSIGN_OR_RETURN(auto commands, control_->TakeReceived());
//   for (const auto& k : commands) {
//     if (dds::IsShutdownFor(k, "col-replay", trusted)) stopping_ = true;
//   }
//
// Safe from any thread. IsShutdownFor logs (at most once a minute per
// participant) a shutdown it refuses from an untrusted participant.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "idl/dds/reader.h"
#include "idl/proto/control.pb.h"

namespace col::dds {

// The role part of an address: "col-actor" of "col-actor/3"; the address itself
// when it has no "/id".
std::string_view RoleOf(std::string_view address);

// True when `control` addresses the process at `self` by target and sender
// name (the first two rules above).
bool Addresses(const Control& control, std::string_view self);

// True when `control`, written by participant `from`, is for the process at
// `self` and that process trusts `from` (all three rules above).
bool Addresses(const Control& control, std::string_view self, std::string_view from,
               const std::vector<std::string>& trusted);

// True when the received message is a CONTROL_SHUTDOWN the process at `self`
// obeys (Addresses with its writer's participant).
bool IsShutdownFor(const Received<Control>& control, std::string_view self,
                   const std::vector<std::string>& trusted);

}  // namespace col::dds
