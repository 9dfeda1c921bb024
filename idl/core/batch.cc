#include "idl/core/batch.h"

#include <algorithm>
#include <string>

namespace col {

void Batch::Resize(int n, int obs_dim_, int action_dim_) {
  size = n;
  obs_dim = obs_dim_;
  action_dim = action_dim_;
  const auto rows = static_cast<size_t>(n);
  obs.resize(rows * static_cast<size_t>(obs_dim));
  action.resize(rows * static_cast<size_t>(action_dim));
  reward.resize(rows);
  next_obs.resize(rows * static_cast<size_t>(obs_dim));
  terminal.resize(rows);
  truncated.resize(rows);
  item_id.resize(rows);
  buffer.resize(rows);
  probability.resize(rows);
  weight.resize(rows);
  policy_version.resize(rows);
  actor_id.clear();  // the queue selector's table fills them
  episode_id.clear();
}

int Batch::CountExpert() const {
  return static_cast<int>(std::count(buffer.begin(), buffer.end(), BUFFER_EXPERT));
}

namespace {

template <typename Repeated, typename Vector>
void Assign(const Vector& v, Repeated* field) {
  field->Reserve(static_cast<int>(v.size()));
  for (const auto& x : v) field->Add(x);
}

template <typename Repeated, typename T>
Status CopyChecked(const Repeated& field, size_t expected, const char* name, std::vector<T>* out) {
  if (static_cast<size_t>(field.size()) != expected) {
    return InvalidArgument(std::string("sample batch: ") + name + " has " +
                           std::to_string(field.size()) + " values, expected " +
                           std::to_string(expected));
  }
  out->assign(field.begin(), field.end());
  return Status::Ok();
}

}  // namespace

void BatchToProto(const Batch& b, SampleBatch* out) {
  out->set_batch_size(static_cast<uint32_t>(b.size));
  out->set_obs_dim(static_cast<uint32_t>(b.obs_dim));
  out->set_action_dim(static_cast<uint32_t>(b.action_dim));
  out->mutable_obs()->Assign(b.obs.begin(), b.obs.end());
  out->mutable_action()->Assign(b.action.begin(), b.action.end());
  out->mutable_reward()->Assign(b.reward.begin(), b.reward.end());
  out->mutable_next_obs()->Assign(b.next_obs.begin(), b.next_obs.end());
  Assign(b.terminal, out->mutable_terminal());
  Assign(b.truncated, out->mutable_truncated());
  out->mutable_item_id()->Assign(b.item_id.begin(), b.item_id.end());
  Assign(b.buffer, out->mutable_buffer());
  out->mutable_probability()->Assign(b.probability.begin(), b.probability.end());
  out->mutable_weight()->Assign(b.weight.begin(), b.weight.end());
  out->mutable_policy_version()->Assign(b.policy_version.begin(), b.policy_version.end());
  out->mutable_actor_id()->Assign(b.actor_id.begin(), b.actor_id.end());
  out->mutable_episode_id()->Assign(b.episode_id.begin(), b.episode_id.end());
}

Result<Batch> BatchFromProto(const SampleBatch& p) {
  if (!p.error().empty()) return Unavailable("replay returned no batch: " + p.error());
  if (p.obs_dim() == 0 || p.action_dim() == 0) {
    return InvalidArgument("sample batch: obs_dim " + std::to_string(p.obs_dim()) +
                           " and action_dim " + std::to_string(p.action_dim()) +
                           " must be positive");
  }
  Batch b;
  b.size = static_cast<int>(p.batch_size());
  b.obs_dim = static_cast<int>(p.obs_dim());
  b.action_dim = static_cast<int>(p.action_dim());
  const size_t n = p.batch_size();
  COL_RETURN_IF_ERROR(CopyChecked(p.obs(), n * p.obs_dim(), "obs", &b.obs));
  COL_RETURN_IF_ERROR(CopyChecked(p.action(), n * p.action_dim(), "action", &b.action));
  COL_RETURN_IF_ERROR(CopyChecked(p.reward(), n, "reward", &b.reward));
  COL_RETURN_IF_ERROR(CopyChecked(p.next_obs(), n * p.obs_dim(), "next_obs", &b.next_obs));
  COL_RETURN_IF_ERROR(CopyChecked(p.terminal(), n, "terminal", &b.terminal));
  COL_RETURN_IF_ERROR(CopyChecked(p.truncated(), n, "truncated", &b.truncated));
  COL_RETURN_IF_ERROR(CopyChecked(p.item_id(), n, "item_id", &b.item_id));
  COL_RETURN_IF_ERROR(CopyChecked(p.probability(), n, "probability", &b.probability));
  COL_RETURN_IF_ERROR(CopyChecked(p.weight(), n, "weight", &b.weight));
  if (p.buffer_size() != static_cast<int>(n)) {
    return InvalidArgument("sample batch: buffer has " + std::to_string(p.buffer_size()) +
                           " values, expected " + std::to_string(n));
  }
  b.buffer.reserve(n);
  for (int v : p.buffer()) b.buffer.push_back(static_cast<BufferKind>(v));
  // Older senders may omit policy versions; treat that as unknown (0).
  if (p.policy_version_size() == 0) {
    b.policy_version.assign(n, 0);
  } else {
    COL_RETURN_IF_ERROR(CopyChecked(p.policy_version(), n, "policy_version", &b.policy_version));
  }
  // Episode keys come together or not at all (only the queue selector sends them).
  if (p.actor_id_size() > 0 || p.episode_id_size() > 0) {
    COL_RETURN_IF_ERROR(CopyChecked(p.actor_id(), n, "actor_id", &b.actor_id));
    COL_RETURN_IF_ERROR(CopyChecked(p.episode_id(), n, "episode_id", &b.episode_id));
  }
  return b;
}

}  // namespace col
