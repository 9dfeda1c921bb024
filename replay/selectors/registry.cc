#include "replay/selectors/registry.h"

#include <cmath>

#include "replay/selectors/queue.h"
#include "replay/selectors/uniform.h"

namespace col::replay {

namespace {

bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

const char* SelectorNames() { return "fixed_ratio, uniform, prioritized, queue"; }

Status ValidateSelectorConfig(const SelectorConfig& c) {
  if (c.name == "fixed_ratio") {
    if (!InRange(c.fixed_ratio.expert_fraction, 0.0, 1.0)) {
      return InvalidArgument("selector fixed_ratio: expert_fraction " +
                             std::to_string(c.fixed_ratio.expert_fraction) + " is outside [0, 1]");
    }
  } else if (c.name == "prioritized") {
    const PrioritizedConfig& p = c.prioritized;
    if (!InRange(p.alpha, 0.0, 10.0)) {
      return InvalidArgument("selector prioritized: alpha " + std::to_string(p.alpha) +
                             " is outside [0, 10]");
    }
    if (!InRange(p.beta, 0.0, 10.0) || !InRange(p.beta_final, 0.0, 10.0)) {
      return InvalidArgument("selector prioritized: beta/beta_final must be in [0, 10]");
    }
    if (!InRange(p.epsilon, 1e-30, 1e30)) {
      return InvalidArgument("selector prioritized: epsilon must be positive");
    }
    if (!InRange(p.expert_bonus, 0.0, 1e30)) {
      return InvalidArgument("selector prioritized: expert_bonus must be >= 0");
    }
    if (!InRange(p.initial_priority, 1e-30, 1e30)) {
      return InvalidArgument("selector prioritized: initial_priority must be positive");
    }
  } else if (c.name != "uniform" && c.name != "queue") {
    return InvalidArgument("selector '" + c.name + "' is unknown; known: " + SelectorNames());
  }
  return Status::Ok();
}

Result<std::unique_ptr<Selector>> MakeSelector(const SelectorConfig& c) {
  COL_RETURN_IF_ERROR(ValidateSelectorConfig(c));
  std::unique_ptr<Selector> s;
  if (c.name == "fixed_ratio") {
    s = std::make_unique<FixedRatioSelector>(c.fixed_ratio);
  } else if (c.name == "uniform") {
    s = std::make_unique<UniformSelector>();
  } else if (c.name == "prioritized") {
    s = std::make_unique<PrioritizedSelector>(c.prioritized);
  } else {
    s = std::make_unique<QueueSelector>();
  }
  return s;
}

}  // namespace col::replay
