#include "learner/dapg/on_policy_episodes.h"

#include <string>

namespace col::learner {
namespace {

// Appends row `i` of `from` to `to` (dims already checked equal).
void AppendRow(const Batch& from, int i, Batch* to) {
  const auto row = static_cast<size_t>(i);
  const auto obs = static_cast<size_t>(from.obs_dim);
  const auto act = static_cast<size_t>(from.action_dim);
  to->obs.insert(to->obs.end(), from.obs.begin() + static_cast<std::ptrdiff_t>(row * obs),
                 from.obs.begin() + static_cast<std::ptrdiff_t>((row + 1) * obs));
  to->next_obs.insert(to->next_obs.end(),
                      from.next_obs.begin() + static_cast<std::ptrdiff_t>(row * obs),
                      from.next_obs.begin() + static_cast<std::ptrdiff_t>((row + 1) * obs));
  to->action.insert(to->action.end(), from.action.begin() + static_cast<std::ptrdiff_t>(row * act),
                    from.action.begin() + static_cast<std::ptrdiff_t>((row + 1) * act));
  to->reward.push_back(from.reward[row]);
  to->terminal.push_back(from.terminal[row]);
  to->truncated.push_back(from.truncated[row]);
  to->item_id.push_back(from.item_id[row]);
  to->buffer.push_back(BUFFER_AGENT);
  to->probability.push_back(1.0f);
  to->weight.push_back(1.0f);
  to->policy_version.push_back(from.policy_version[row]);
  to->actor_id.push_back(from.actor_id[row]);
  to->episode_id.push_back(from.episode_id[row]);
  ++to->size;
}

void Append(const Batch& from, Batch* to) {
  for (int i = 0; i < from.size; ++i) AppendRow(from, i, to);
}

}  // namespace

OnPolicyEpisodes::OnPolicyEpisodes(int obs_dim, int action_dim)
    : obs_dim_(obs_dim), action_dim_(action_dim) {}

void OnPolicyEpisodes::Expect(uint64_t version) {
  if (version == version_) return;
  for (const auto& [key, rows] : running_) {
    dropped_rows_ += static_cast<uint64_t>(rows.size);
    Taint(key);
  }
  for (const Batch& e : complete_) dropped_rows_ += static_cast<uint64_t>(e.size);
  running_.clear();
  complete_.clear();
  complete_steps_ = 0;
  version_ = version;
}

void OnPolicyEpisodes::Taint(const Key& key) {
  // Keys of episodes that never end (an actor killed mid-episode) would pile up.
  if (tainted_.size() >= kMaxTainted) tainted_.clear();
  tainted_.insert(key);
}

int OnPolicyEpisodes::in_progress() const { return static_cast<int>(running_.size()); }

Status OnPolicyEpisodes::Add(const Batch& b) {
  if (b.obs_dim != obs_dim_ || b.action_dim != action_dim_) {
    return InvalidArgument("on-policy batch: obs_dim/action_dim are " + std::to_string(b.obs_dim) +
                           "/" + std::to_string(b.action_dim) + ", expected " +
                           std::to_string(obs_dim_) + "/" + std::to_string(action_dim_));
  }
  const auto n = static_cast<size_t>(b.size);
  if (b.actor_id.size() != n || b.episode_id.size() != n) {
    return InvalidArgument("on-policy batch: rows carry no actor and episode (actor_id " +
                           std::to_string(b.actor_id.size()) + ", episode_id " +
                           std::to_string(b.episode_id.size()) + " of " + std::to_string(n) +
                           "): col-replay must serve with --selector queue");
  }
  if (const int experts = b.CountExpert(); experts > 0) {
    return InvalidArgument("on-policy batch: " + std::to_string(experts) +
                           " expert rows (DAPG's iterations use its own trajectories only)");
  }
  for (size_t i = 0; i < n; ++i) {
    const Key key{b.actor_id[i], b.episode_id[i]};
    const bool ends = b.terminal[i] != 0 || b.truncated[i] != 0;
    if (b.policy_version[i] != version_ || tainted_.count(key) > 0) {
      // Another policy acted this row, or an earlier row of its episode: the
      // episode is not one policy's from its start, and is dropped to its end.
      if (auto it = running_.find(key); it != running_.end()) {
        dropped_rows_ += static_cast<uint64_t>(it->second.size);
        running_.erase(it);
      }
      ++dropped_rows_;
      if (ends) {
        tainted_.erase(key);
      } else {
        Taint(key);
      }
      continue;
    }
    Batch& episode = running_[key];
    if (episode.size == 0) {
      episode.obs_dim = obs_dim_;
      episode.action_dim = action_dim_;
    }
    AppendRow(b, static_cast<int>(i), &episode);
    if (ends) {
      complete_steps_ += static_cast<uint64_t>(episode.size);
      complete_.push_back(std::move(episode));
      running_.erase(key);
    }
  }
  return Status::Ok();
}

Batch OnPolicyEpisodes::Take(int n) {
  COL_CHECK(n > 0 && n <= complete());
  Batch out;
  out.obs_dim = obs_dim_;
  out.action_dim = action_dim_;
  for (int k = 0; k < n; ++k) {
    complete_steps_ -= static_cast<uint64_t>(complete_.front().size);
    Append(complete_.front(), &out);
    complete_.pop_front();
  }
  return out;
}

}  // namespace col::learner
