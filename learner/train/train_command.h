// Binds col-train's flags and TOML config file onto TrainConfig (CLI11), with
// the variant's defaults for every learner field the user did not set, and
// writes the resolved config back as TOML. One binding per field is the single
// source of its flag, config key, help text and resolved value. A TrainFlags is
// not thread-safe: one owner (main), which parses and then resolves once.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "learner/train/train_config.h"

namespace CLI {
class App;
}

namespace col::learner {

class TrainFlags {
 public:
  // Adds the training flags to `app` (top level of col-train), bound to `*config`.
  TrainFlags(CLI::App* app, TrainConfig* config);
  ~TrainFlags();
  TrainFlags(const TrainFlags&) = delete;
  TrainFlags& operator=(const TrainFlags&) = delete;

  // After parsing: fills learner fields the user did not set from the named
  // variant's defaults, parses the enum-valued fields, and validates. The error
  // names the field.
  Status Resolve();

  // The resolved config as TOML (every field, with its help as a comment); it
  // loads back through --config to the same TrainConfig.
  std::string ToToml() const;

  const std::string& log_level() const { return log_level_; }

 private:
  struct Binding;
  template <typename T>
  void Bind(const std::string& key, T* target, const std::string& help);
  template <typename T>
  void BindLearner(const std::string& key, T CoLConfig::*member, const std::string& help);
  template <typename T>
  void BindDapg(const std::string& key, T DapgConfig::*member, const std::string& help);
  // Whether `b` is a setting of the configured variant (run-wide keys always are).
  bool Applies(const Binding& b) const;
  void BindEnum(const std::string& key, std::string* target, const std::string& help,
                std::function<std::string(const CoLConfig&)> from_variant);

  CLI::App* app_;
  TrainConfig* config_;
  std::vector<std::unique_ptr<Binding>> bindings_;
  std::string log_level_ = "info";
  std::string pretrain_loss_, train_loss_, activation_, critic_join_;
};

}  // namespace col::learner
