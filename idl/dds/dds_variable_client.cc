#include "idl/dds/dds_variable_client.h"

#include <algorithm>

#include "idl/dds/topics.h"

namespace col::dds {

Result<std::unique_ptr<DdsVariableClient>> DdsVariableClient::Create(Participant& participant) {
  COL_ASSIGN_OR_RETURN(auto reader, Reader<WeightSnapshot>::Create(participant, kWeights));
  return std::unique_ptr<DdsVariableClient>(new DdsVariableClient(std::move(reader)));
}

Result<std::optional<WeightSnapshot>> DdsVariableClient::Poll() {
  COL_ASSIGN_OR_RETURN(auto snapshots, weights_->Take());
  if (snapshots.empty()) return std::optional<WeightSnapshot>();
  WeightSnapshot& w = snapshots.back();
  newest_version_ = std::max(newest_version_, w.version());
  if (returned_ && w.version() <= *returned_) return std::optional<WeightSnapshot>();
  returned_ = w.version();
  return std::optional<WeightSnapshot>(std::move(w));
}

}  // namespace col::dds
