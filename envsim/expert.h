// Scripted experts: controllers that produce demonstrations. An Expert is not
// thread-safe: one owner, one environment.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "idl/base/status.h"

namespace col::envsim {

class Expert {
 public:
  virtual ~Expert() = default;
  // Called after each environment Reset, with the episode's seed (for any noise streams).
  virtual void Reset(uint64_t seed) = 0;
  // Writes the action for observation `obs`. REQUIRES: sizes match the env spec.
  virtual void Act(std::span<const float> obs, std::span<float> action) = 0;
};

// How to degrade an expert so its demonstrations resemble an imperfect pilot.
struct ExpertQuality {
  float noise = 0.0f;     // std of Gaussian noise added to every action component
  float sluggish = 0.0f;  // probability of repeating the previous action instead of acting
};

// Makes the named scripted expert for an environment ("heuristic"), optionally
// degraded. NotFound when that env has no such expert.
Result<std::unique_ptr<Expert>> MakeExpert(const std::string& env_name, const std::string& expert,
                                           const ExpertQuality& quality = {});

}  // namespace col::envsim
