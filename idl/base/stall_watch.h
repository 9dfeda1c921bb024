// Stalls said once, not once per poll: StallWatch notices that something a
// process waits for (batches, sample requests, chunks, weights) has stopped
// coming and when it comes back; RunGapWatch notices that the process itself did
// not run (SIGSTOP, a suspended host, CPU starvation). Both are pure logic on a
// caller's clock so they can be tested without sleeping; the caller logs, with
// what it waits for. Each of them has one owner (not thread-safe).
//
// RunGapMonitor is the process-wide use of RunGapWatch: a thread of its own that
// ticks four times a second, so a main loop blocked in a write is not mistaken
// for a stopped process. It logs each gap and counts them; gaps() may be read
// from any thread, so a loop that found its peers silent can tell whether the
// silence was its own.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>

namespace col {

class StallWatch {
 public:
  using Clock = std::chrono::steady_clock;

  // A stall is something missing for `after` or longer, counted from `start`.
  StallWatch(std::chrono::milliseconds after, Clock::time_point start);

  // What was awaited arrived at `now`. When a stall had been reported, returns
  // how long it had been missing (to say "again after 31.2 s").
  std::optional<Clock::duration> Arrived(Clock::time_point now);
  // True exactly once per stall: the first call at which nothing has arrived
  // for `after`.
  bool StalledNow(Clock::time_point now);
  // Counts afresh from `now`, forgetting a stall in progress (nothing was
  // expected before: a phase began, a peer was just discovered).
  void Reset(Clock::time_point now);

  Clock::duration missing_for(Clock::time_point now) const { return now - last_; }
  bool stalled() const { return reported_; }

 private:
  std::chrono::milliseconds after_;
  Clock::time_point last_;
  bool reported_ = false;
};

class RunGapWatch {
 public:
  using Clock = std::chrono::steady_clock;

  // A gap is two consecutive Ticks `gap` or more apart.
  RunGapWatch(std::chrono::milliseconds gap, Clock::time_point start);

  // Called from a loop that normally comes round many times a second: returns
  // the time since the previous Tick when it is a gap.
  std::optional<Clock::duration> Tick(Clock::time_point now);

 private:
  std::chrono::milliseconds gap_;
  Clock::time_point last_;
};

class RunGapMonitor {
 public:
  // Logs "`process` did not run for X s (...)" for each gap of `gap` or more.
  RunGapMonitor(std::string process, std::chrono::milliseconds gap);
  ~RunGapMonitor();  // stops and joins its thread (within a tick)
  RunGapMonitor(const RunGapMonitor&) = delete;
  RunGapMonitor& operator=(const RunGapMonitor&) = delete;

  // Gaps seen since construction.
  uint64_t gaps() const { return gaps_.load(std::memory_order_acquire); }

 private:
  const std::string process_;
  const std::chrono::milliseconds gap_;
  std::atomic<uint64_t> gaps_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace col
