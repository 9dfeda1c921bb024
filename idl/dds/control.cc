#include "idl/dds/control.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "idl/base/log.h"

namespace col::dds {

std::string_view RoleOf(std::string_view address) { return address.substr(0, address.find('/')); }

bool Addresses(const Control& control, std::string_view self) {
  if (control.sender() == self) return false;
  const std::string_view target = control.target();
  return target.empty() || target == self || target == RoleOf(self);
}

bool Addresses(const Control& control, std::string_view self, std::string_view from,
               const std::vector<std::string>& trusted) {
  if (!Addresses(control, self)) return false;
  return trusted.empty() || std::find(trusted.begin(), trusted.end(), from) != trusted.end();
}

bool IsShutdownFor(const Received<Control>& received, std::string_view self,
                   const std::vector<std::string>& trusted) {
  const Control& k = received.message;
  if (k.command() != CONTROL_SHUTDOWN) return false;
  if (Addresses(k, self, received.from.participant, trusted)) return true;
  if (Addresses(k, self)) {
    static EveryPeriod every(std::chrono::minutes(1));
    if (every.ShouldLog(received.from.participant)) {
      spdlog::warn(
          "col/control: ignored a shutdown (sender '{}') from participant {}: not the launcher "
          "this process obeys (--control-from)",
          k.sender(), received.from.participant);
    }
  }
  return false;
}

}  // namespace col::dds
