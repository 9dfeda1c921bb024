// ScriptedInput: the stand-in pilot of tests and benchmarks. It flies with a
// scripted expert (the lander's heuristic) on the streamed observations, asks
// for control after take_after_steps watched steps, holds it for hold_steps
// (the actor gives it back after exactly that many steps), then watches
// watch_after_steps more steps and quits. Not thread-safe: one owner.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "actors/pilot/input.h"
#include "envsim/expert.h"
#include "idl/base/status.h"

namespace col::pilot {

struct ScriptedInputConfig {
  std::string expert = "heuristic";  // envsim expert flying for the pilot
  uint64_t take_after_steps = 50;    // watched steps before asking for control
  uint32_t hold_steps = 100;         // pilot-driven steps (0: hold until stopped)
  uint64_t watch_after_steps = 50;   // steps watched after giving control back, then quit
};

class ScriptedInput : public PilotInput {
 public:
  // NotFound (a flag value: the caller makes it a usage error) when `env_name`
  // has no such expert.
  static Result<std::unique_ptr<ScriptedInput>> Create(const std::string& env_name,
                                                       const ScriptedInputConfig& config);
  PilotIntent Frame(const PilotView& view, std::span<float> action) override;
  std::string device() const override { return "scripted:" + config_.expert; }

 private:
  ScriptedInput(std::unique_ptr<envsim::Expert> expert, const ScriptedInputConfig& config)
      : expert_(std::move(expert)), config_(config) {}
  std::unique_ptr<envsim::Expert> expert_;
  const ScriptedInputConfig config_;
  bool asked_ = false;
  std::optional<uint64_t> episode_;  // the episode the expert was last reset for
};

}  // namespace col::pilot
