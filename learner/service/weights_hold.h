// WeightsHold: when col-learner may put the next weight snapshot on col/weights.
// The topic is reliable with KeepLast 1, so a snapshot written while the previous
// one is still being repaired to a reader replaces it there: on a lossy link a
// snapshot of many fragments needs a few round trips, and a learner publishing
// every 17 ms starved such a reader completely (issue 14, netns_faults). A due
// snapshot therefore waits until every reliable reader has acknowledged the
// previous one, or until that one has been out for max_hold (a stopped or
// cut-off reader holds the others back at most that long per snapshot).
// Not thread-safe: one owner (the learner's thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>

namespace col::learner {

class WeightsHold {
 public:
  using Clock = std::chrono::steady_clock;

  // max_hold 0: never wait (every due snapshot goes at once).
  explicit WeightsHold(std::chrono::milliseconds max_hold) : max_hold_(max_hold) {}

  // A snapshot went out at `now`.
  void Published(Clock::time_point now);

  // Whether a due snapshot may go at `now`. `acknowledged` says whether every
  // reliable reader has the previous one; it is asked only while one is out.
  bool Ready(Clock::time_point now, const std::function<bool()>& acknowledged);

  // Due snapshots that had to wait at least once.
  uint64_t held() const { return held_; }
  // Snapshots that went after max_hold without the previous one acknowledged.
  uint64_t timeouts() const { return timeouts_; }

 private:
  const std::chrono::milliseconds max_hold_;
  std::optional<Clock::time_point> out_since_;  // the unacknowledged snapshot's publish time
  bool waiting_ = false;                        // the due snapshot has been held
  uint64_t held_ = 0;
  uint64_t timeouts_ = 0;
};

}  // namespace col::learner
