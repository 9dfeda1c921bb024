// OnPolicyEpisodes: DAPG's iteration batch rebuilt from the replay's queue
// selector over DDS (col-learner). Several actors' rows interleave in the
// queue, each carrying its actor, episode and the policy version that acted.
// Rows are kept per (actor, episode) in the order they come; an episode whose
// last row ends it (terminal or truncated) and whose every row is of the
// expected version is complete, and complete episodes are handed out whole, in
// the order they completed. Rows of any other version are dropped and counted,
// and so is the rest of their episode: on-policy data comes only from the
// current policy, an episode only whole. An on-policy actor takes new weights
// only between episodes (actors/actor_service.cc), so an episode of the
// expected version was acted by it from its first step. Not detected: rows the
// learner never received (a batch answer lost after its request expired, rows
// the FIFO evicted before they were sampled) inside an episode.
// Not thread-safe: one owner (col-learner's thread).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <utility>

#include "idl/base/status.h"
#include "idl/core/batch.h"

namespace col::learner {

class OnPolicyEpisodes {
 public:
  OnPolicyEpisodes(int obs_dim, int action_dim);

  // From now on only rows of policy `version` count; episodes in progress or
  // complete of another version are dropped (counted in dropped_rows).
  void Expect(uint64_t version);
  uint64_t expected() const { return version_; }

  // Adds a queue batch, rows in queue order. InvalidArgument, and nothing
  // added, when the batch has other dims, expert rows, or no actor and episode
  // per row (a replay whose selector is not queue).
  Status Add(const Batch& batch);

  // Complete episodes of the expected version waiting, and their steps.
  int complete() const { return static_cast<int>(complete_.size()); }
  uint64_t complete_steps() const { return complete_steps_; }
  // Episodes of the expected version still running.
  int in_progress() const;

  // The first `n` complete episodes as one batch, episode after episode, each
  // in step order; they are removed. REQUIRES: 0 < n <= complete().
  Batch Take(int n);

  // Rows dropped because another policy version acted them.
  uint64_t dropped_rows() const { return dropped_rows_; }

 private:
  using Key = std::pair<uint32_t, uint64_t>;  // (actor, episode)
  // Most episodes remembered as dropped until their end (then all are forgotten).
  static constexpr size_t kMaxTainted = 4096;
  void Taint(const Key& key);

  int obs_dim_;
  int action_dim_;
  uint64_t version_ = 0;
  std::map<Key, Batch> running_;  // episodes of version_ not yet ended
  std::deque<Batch> complete_;    // ended, oldest first
  std::set<Key> tainted_;         // episodes dropped, whose later rows are dropped too
  uint64_t complete_steps_ = 0;
  uint64_t dropped_rows_ = 0;
};

}  // namespace col::learner
