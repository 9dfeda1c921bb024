// col's one logging facility: spdlog, configured once per process by SetupLogging.
// Use spdlog's API directly (spdlog::info("inserted {} items", n)); spdlog's
// default logger is thread-safe.
//
// EveryPeriod limits a message that can repeat (one bad chunk per millisecond) to
// one line per period per key, and counts what it suppressed. It is safe for
// concurrent use.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>

#include "idl/base/mutex.h"
#include "idl/base/status.h"

namespace col {

// Sets the process-wide log level ("trace", "debug", "info", "warn", "error",
// "off") and the line format "[time] [process] [level] message". Returns
// InvalidArgument for an unknown level name.
Status SetupLogging(const std::string& process_name, const std::string& level);

// The level names SetupLogging accepts, for CLI11's check.
const char* LogLevelNames();

class EveryPeriod {
 public:
  explicit EveryPeriod(std::chrono::steady_clock::duration period = std::chrono::minutes(1))
      : period_(period) {}

  // True when a line for `key` should be logged now. `suppressed` receives how
  // many calls for this key returned false since the last true.
  bool ShouldLog(const std::string& key, uint64_t* suppressed = nullptr);

 private:
  struct Entry {
    std::chrono::steady_clock::time_point last;
    uint64_t suppressed = 0;
  };
  const std::chrono::steady_clock::duration period_;
  Mutex mu_;
  std::map<std::string, Entry> entries_ COL_GUARDED_BY(mu_);
};

}  // namespace col
