#include "idl/base/log.h"

#include <spdlog/spdlog.h>

namespace col {

const char* LogLevelNames() { return "trace, debug, info, warn, error, off"; }

Status SetupLogging(const std::string& process_name, const std::string& level) {
  auto lvl = spdlog::level::from_str(level);
  // from_str maps unknown names to "off"; only accept "off" when asked for.
  if (lvl == spdlog::level::off && level != "off") {
    return InvalidArgument("unknown log level '" + level + "' (expected one of " + LogLevelNames() +
                           ")");
  }
  spdlog::set_level(lvl);
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [" + process_name + "] [%l] %v");
  return Status::Ok();
}

bool EveryPeriod::ShouldLog(const std::string& key, uint64_t* suppressed) {
  const auto now = std::chrono::steady_clock::now();
  MutexLock lock(&mu_);
  auto [it, inserted] = entries_.try_emplace(key);
  Entry& e = it->second;
  if (inserted || now - e.last >= period_) {
    if (suppressed) *suppressed = e.suppressed;
    e.last = now;
    e.suppressed = 0;
    return true;
  }
  ++e.suppressed;
  return false;
}

}  // namespace col
