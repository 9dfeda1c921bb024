#include "replay/client/local_replay_client.h"

namespace col::replay {

Result<bool> LocalReplayClient::Sample(const SampleSpec& spec, Batch* out) {
  Status s = table_->Sample(spec.batch_size, spec.expert_only, spec.timeout, out);
  if (s.code() == StatusCode::kDeadlineExceeded) return false;
  COL_RETURN_IF_ERROR(s);
  return true;
}

}  // namespace col::replay
