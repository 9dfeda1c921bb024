#include "idl/dds/sole_writer.h"

#include <fmt/format.h>

#include <thread>

#include "idl/dds/reader.h"

namespace col::dds {

Status CheckSoleWriter(Participant& participant, const TopicSpec& topic,
                       const google::protobuf::Message& prototype, std::string_view role,
                       std::chrono::milliseconds window) {
  if (window.count() <= 0) return Status::Ok();
  COL_ASSIGN_OR_RETURN(auto probe, ReaderCore::Create(participant, topic, prototype, {}));
  const std::string self = participant.guid_prefix();
  const auto until = std::chrono::steady_clock::now() + window;
  for (;;) {
    for (const WriterId& w : probe->matched_writer_ids()) {
      if (w.participant == self) continue;
      return FailedPrecondition(fmt::format(
          "another {} already serves DDS domain {}: participant {} writes {}. One topology per "
          "domain: stop that one, or give this run its own --dds-domain",
          role, participant.domain_id(), w.participant, topic.name));
    }
    if (std::chrono::steady_clock::now() >= until) return Status::Ok();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace col::dds
