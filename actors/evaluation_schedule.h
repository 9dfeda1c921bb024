// EvaluationSchedule: when an evaluator runs its next evaluation: first as soon
// as it has weights, then every `every_updates` learner steps of the weights in
// use, and (optionally) after `every_seconds` when the weights changed since the
// last one. Pure logic on the caller's clock. Not thread-safe: one owner.
#pragma once

#include <chrono>
#include <cstdint>

namespace col::actors {

class EvaluationSchedule {
 public:
  using Clock = std::chrono::steady_clock;

  // every_updates 0: by time only; every_seconds 0: by updates only.
  EvaluationSchedule(uint64_t every_updates, double every_seconds, Clock::time_point start)
      : every_updates_(every_updates), every_seconds_(every_seconds), last_time_(start) {}

  // True when the weights of `learner_step` are due for an evaluation at `now`.
  bool Due(uint64_t learner_step, Clock::time_point now) const {
    if (!started_) return true;
    const bool by_updates = every_updates_ > 0 && learner_step >= last_step_ + every_updates_;
    const bool by_time =
        every_seconds_ > 0 &&
        std::chrono::duration<double>(now - last_time_).count() >= every_seconds_ &&
        learner_step != last_step_;
    return by_updates || by_time;
  }
  // An evaluation of `learner_step` starts at `now`.
  void Started(uint64_t learner_step, Clock::time_point now) {
    started_ = true;
    last_step_ = learner_step;
    last_time_ = now;
  }

 private:
  const uint64_t every_updates_;
  const double every_seconds_;
  // A plain flag, not std::optional: GCC 12 at -O2 reports the optional's value
  // as maybe-uninitialized once inlined.
  bool started_ = false;
  uint64_t last_step_ = 0;
  Clock::time_point last_time_;
};

}  // namespace col::actors
