#include "actors/retained_chunks.h"

namespace col::actors {

uint64_t RetainedChunks::Bytes(const TransitionChunk& c) {
  // The arrays dominate; the fixed fields and the spec are under 100 bytes.
  return 100 +
         4 * static_cast<uint64_t>(c.obs_size() + c.next_obs_size() + c.action_size() +
                                   c.reward_size()) +
         c.terminal_size() + c.truncated_size() + 8 * c.step_policy_version_size();
}

void RetainedChunks::Sent(const TransitionChunk& chunk, Clock::time_point now) {
  const uint64_t b = Bytes(chunk);
  if (b > config_.max_bytes) {
    ++dropped_chunks_;
    dropped_steps_ += chunk.num_steps();
    return;
  }
  while (!kept_.empty() && bytes_ + b > config_.max_bytes) {
    ++dropped_chunks_;
    dropped_steps_ += kept_.front().chunk.num_steps();
    bytes_ -= Bytes(kept_.front().chunk);
    kept_.pop_front();
  }
  kept_.push_back({chunk, now});
  bytes_ += b;
}

std::vector<const TransitionChunk*> RetainedChunks::Update(const InsertCredit& credit,
                                                           const ActorCredit* grant,
                                                           Clock::time_point now) {
  std::vector<const TransitionChunk*> again;
  lost_again_ = false;
  const bool new_replay =
      replay_incarnation_ != 0 && credit.replay_incarnation() != replay_incarnation_;
  if (new_replay) ++replay_restarts_;
  if (credit.replay_incarnation() != 0) replay_incarnation_ = credit.replay_incarnation();
  const uint64_t durable = grant ? grant->durable_sequence() : 0;
  while (!kept_.empty() && kept_.front().chunk.sequence() < durable) {
    bytes_ -= Bytes(kept_.front().chunk);
    kept_.pop_front();
  }
  if (kept_.empty()) return again;
  // What this replay lacks: from its received horizon up to the end of the gap
  // (or everything when there is no gap, or it has nothing of this actor).
  const uint64_t from = grant ? grant->received_sequence() : 0;
  const uint64_t to =
      grant && grant->received_after_gap() > from ? grant->received_after_gap() : UINT64_MAX;
  bool due = new_replay;
  if (!due) {
    for (const Kept& k : kept_) {
      if (k.chunk.sequence() < from) continue;
      // The oldest missing one decides; none missing: nothing to do.
      due = k.chunk.sequence() < to && now - k.sent >= config_.resend_after;
      break;
    }
  }
  if (!due) return again;
  for (Kept& k : kept_) {
    if (k.chunk.sequence() < from || k.chunk.sequence() >= to) continue;
    if (!new_replay && k.sent_again) lost_again_ = true;
    again.push_back(&k.chunk);
    k.sent = now;
    k.sent_again = true;
  }
  resent_ += again.size();
  return again;
}

}  // namespace col::actors
