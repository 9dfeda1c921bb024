#include "idl/dds/control.h"

namespace col::dds {

std::string_view RoleOf(std::string_view address) { return address.substr(0, address.find('/')); }

bool Addresses(const Control& control, std::string_view self) {
  if (control.sender() == self) return false;
  const std::string_view target = control.target();
  return target.empty() || target == self || target == RoleOf(self);
}

bool IsShutdownFor(const Control& control, std::string_view self) {
  return control.command() == CONTROL_SHUTDOWN && Addresses(control, self);
}

}  // namespace col::dds
