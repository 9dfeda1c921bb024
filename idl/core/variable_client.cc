#include "idl/core/variable_client.h"

namespace col {

Result<std::optional<WeightSnapshot>> LocalVariableClient::Poll() {
  const uint64_t v = source_->variables_version();
  if (returned_ && *returned_ == v) return std::optional<WeightSnapshot>();
  returned_ = v;
  return std::optional<WeightSnapshot>(source_->Variables());
}

}  // namespace col
