#include "idl/dds/topics.h"

#include <array>

namespace col::dds {

std::span<const TopicSpec> AllTopics() {
  static constexpr std::array<TopicSpec, 12> kAll = {
      kTransitions.spec,   kEpisodes.spec,     kWeights.spec,        kSampleRequests.spec,
      kSampleBatches.spec, kPriorities.spec,   kDemonstrations.spec, kStats.spec,
      kControl.spec,       kInsertCredit.spec, kPilotCommands.spec,  kActorLive.spec,
  };
  return kAll;
}

}  // namespace col::dds
