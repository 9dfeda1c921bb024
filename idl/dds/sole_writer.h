// One topology per DDS domain: col-replay must be the only writer of
// col/sample_batches on its domain and col-learner the only writer of
// col/weights, or a second one cross-talks with the first (actors pace on the
// wrong credit, the learner trains from both). At start each checks that no
// other participant writes its topic and refuses to run otherwise. A free
// function: call it from the thread that owns `participant`.
#pragma once

#include <chrono>
#include <string_view>

#include "idl/base/status.h"
#include "idl/dds/participant.h"
#include "idl/dds/topics.h"

namespace google::protobuf {
class Message;
}

namespace col::dds {

// Watches `topic` for `window` (discovery takes a moment) with a reader of its
// own and returns FailedPrecondition naming the first writer of another
// participant it sees ("another col-replay already serves DDS domain 7:
// participant 01.0f…"). `prototype` is of the topic's message type.
// A window of 0 skips the check.
Status CheckSoleWriter(Participant& participant, const TopicSpec& topic,
                       const google::protobuf::Message& prototype, std::string_view role,
                       std::chrono::milliseconds window);

}  // namespace col::dds
