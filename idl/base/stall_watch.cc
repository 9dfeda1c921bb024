#include "idl/base/stall_watch.h"

#include <spdlog/spdlog.h>

#include <utility>

#include "idl/base/clock.h"

namespace col {

StallWatch::StallWatch(std::chrono::milliseconds after, Clock::time_point start)
    : after_(after), last_(start) {}

std::optional<StallWatch::Clock::duration> StallWatch::Arrived(Clock::time_point now) {
  const Clock::duration missing = now - last_;
  last_ = now;
  if (!reported_) return std::nullopt;
  reported_ = false;
  return missing;
}

bool StallWatch::StalledNow(Clock::time_point now) {
  if (reported_ || now - last_ < after_) return false;
  reported_ = true;
  return true;
}

void StallWatch::Reset(Clock::time_point now) {
  last_ = now;
  reported_ = false;
}

RunGapWatch::RunGapWatch(std::chrono::milliseconds gap, Clock::time_point start)
    : gap_(gap), last_(start) {}

std::optional<RunGapWatch::Clock::duration> RunGapWatch::Tick(Clock::time_point now) {
  const Clock::duration since = now - last_;
  last_ = now;
  if (since < gap_) return std::nullopt;
  return since;
}

RunGapMonitor::RunGapMonitor(std::string process, std::chrono::milliseconds gap)
    : process_(std::move(process)), gap_(gap) {
  thread_ = std::thread([this] {
    RunGapWatch watch(gap_, std::chrono::steady_clock::now());
    while (!stop_.load(std::memory_order_relaxed)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      if (const auto g = watch.Tick(std::chrono::steady_clock::now())) {
        gaps_.fetch_add(1, std::memory_order_release);
        spdlog::warn(
            "{} did not run for {:.1f} s (stopped, a suspended host or CPU starvation); its "
            "peers may have given it up for that long",
            process_, ToSeconds(*g));
      }
    }
  });
}

RunGapMonitor::~RunGapMonitor() {
  stop_.store(true, std::memory_order_relaxed);
  thread_.join();
}

}  // namespace col
