// Time helpers shared by every process: wall-clock Unix seconds for messages
// and files, and durations as seconds. Plain functions: thread-safe.
#pragma once

#include <chrono>
#include <cstdint>

namespace col {

// Seconds since the Unix epoch (system clock), as stamped into messages and CSV rows.
inline double UnixSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Nanoseconds since the Unix epoch (system clock): send and apply times of a
// pilot's actions, comparable between processes on one host.
inline uint64_t UnixNanos() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

// A duration in seconds.
template <typename Rep, typename Period>
double ToSeconds(std::chrono::duration<Rep, Period> d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace col
