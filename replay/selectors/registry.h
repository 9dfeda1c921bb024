// Selector configuration by name and the factory the ReplayTable uses.
// Stateless functions: safe for concurrent use. The selectors they make are not
// thread-safe (one owner, see interface.h).
#pragma once

#include <memory>
#include <string>

#include "idl/base/status.h"
#include "replay/selectors/fixed_ratio.h"
#include "replay/selectors/interface.h"
#include "replay/selectors/prioritized.h"

namespace col::replay {

struct SelectorConfig {
  // "fixed_ratio" (CoL), "uniform" (DDPG), "prioritized" (CoL+PER) or "queue" (on-policy).
  std::string name = "fixed_ratio";
  // Used when name is "fixed_ratio".
  FixedRatioConfig fixed_ratio;
  // Used when name is "prioritized".
  PrioritizedConfig prioritized;
};

// Checks the config; InvalidArgument names the bad field.
Status ValidateSelectorConfig(const SelectorConfig& config);

// Makes the named selector. InvalidArgument for an unknown name or a bad field.
Result<std::unique_ptr<Selector>> MakeSelector(const SelectorConfig& config);

// "fixed_ratio, uniform, prioritized, queue", for flags' help and checks.
const char* SelectorNames();

}  // namespace col::replay
