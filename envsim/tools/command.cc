#include "envsim/tools/command.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "envsim/environment.h"
#include "envsim/expert.h"
#include "envsim/gym_rng.h"
#include "idl/base/main_runner.h"

namespace col::envsim {
namespace {

// Policies for rollout that are not scripted experts.
class ConstantPolicy final : public Expert {
 public:
  explicit ConstantPolicy(std::vector<float> action) : action_(std::move(action)) {}
  void Reset(uint64_t) override {}
  void Act(std::span<const float>, std::span<float> action) override {
    std::copy(action_.begin(), action_.end(), action.begin());
  }

 private:
  std::vector<float> action_;
};

// Uniform actions from numpy.random.RandomState(seed), as gym's reference
// random_returns.csv was made.
class RandomPolicy final : public Expert {
 public:
  explicit RandomPolicy(const EnvironmentSpec& spec) : spec_(spec) {}
  void Reset(uint64_t seed) override {
    rng_ = NumpyRandomState::FromLegacySeed(static_cast<uint32_t>(seed));
  }
  void Act(std::span<const float>, std::span<float> action) override {
    for (size_t i = 0; i < action.size(); ++i) {
      action[i] = static_cast<float>(rng_.Uniform(spec_.action_low[i], spec_.action_high[i]));
    }
  }

 private:
  EnvironmentSpec spec_;
  NumpyRandomState rng_ = NumpyRandomState::FromLegacySeed(0);
};

}  // namespace

Result<std::unique_ptr<Expert>> MakeScriptedPolicy(const std::string& name,
                                                   const EnvironmentSpec& spec,
                                                   const ExpertQuality& quality) {
  COL_RETURN_IF_ERROR(CheckExpertQuality(quality).WithContext("--noise/--sluggish"));
  std::unique_ptr<Expert> policy;
  if (name == "random") {
    policy = std::make_unique<RandomPolicy>(spec);
  } else if (name == "zero") {
    policy = std::make_unique<ConstantPolicy>(std::vector<float>(spec.action_dim, 0.0f));
  } else if (name.starts_with("constant:")) {
    std::vector<float> action;
    std::string rest = name.substr(9);
    for (size_t pos = 0; pos <= rest.size();) {
      const size_t comma = std::min(rest.find(',', pos), rest.size());
      try {
        size_t used = 0;
        const std::string cell = rest.substr(pos, comma - pos);
        action.push_back(std::stof(cell, &used));
        if (used != cell.size()) throw std::invalid_argument(cell);
      } catch (const std::exception&) {
        return InvalidArgument("--policy " + name + ": '" + rest.substr(pos, comma - pos) +
                               "' is not a number");
      }
      pos = comma + 1;
    }
    if (static_cast<int>(action.size()) != spec.action_dim) {
      return InvalidArgument("--policy " + name + ": " + std::to_string(action.size()) +
                             " values, env " + spec.name + " has action dim " +
                             std::to_string(spec.action_dim));
    }
    policy = std::make_unique<ConstantPolicy>(std::move(action));
  } else if (name == "heuristic") {
    return FlagValueError(MakeExpert(spec.name, "heuristic", quality));
  } else {
    return InvalidArgument("--policy '" + name +
                           "': expected heuristic, random, zero or constant:A,B");
  }
  if (quality.noise == 0.0f && quality.sluggish == 0.0f) return policy;
  return std::unique_ptr<Expert>(std::make_unique<DegradedExpert>(
      std::move(policy), quality, spec.action_low, spec.action_high));
}

Result<std::vector<uint64_t>> ParseSeeds(const std::string& text) {
  std::vector<uint64_t> seeds;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    const std::string part = text.substr(start, comma - start);
    const auto bad = [&] {
      return InvalidArgument("--seeds: '" + part + "' is not N or A-B (in '" + text + "')");
    };
    if (part.empty() || part.find_first_not_of("0123456789-") != std::string::npos) return bad();
    const size_t dash = part.find('-');
    try {
      const uint64_t a = std::stoull(part.substr(0, dash));
      const uint64_t b = dash == std::string::npos ? a : std::stoull(part.substr(dash + 1));
      if (b < a || b - a >= 10'000'000) return bad();
      for (uint64_t s = a; s <= b; ++s) seeds.push_back(s);
    } catch (const std::exception&) {
      return bad();
    }
    start = comma + 1;
  }
  if (seeds.empty()) return InvalidArgument("--seeds: empty");
  return seeds;
}

void AddQualityFlags(CLI::App* cmd, ExpertQuality* q) {
  cmd->add_option("--noise", q->noise, "std of Gaussian action noise")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--sluggish", q->sluggish, "probability of repeating the previous action")
      ->check(CLI::Range(0.0, 1.0));
}

Status CreateParentDirs(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return Status::Ok();
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec)
    return Unavailable("--out " + path + ": cannot create " + parent.string() + ": " +
                       ec.message());
  return Status::Ok();
}

}  // namespace col::envsim
