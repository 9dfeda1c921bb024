// The environment and expert registry: one table of every task, its gym aliases
// and its scripted experts. Read-only after static initialisation of constants;
// the functions are safe to call from any thread.
#include <functional>
#include <string>
#include <vector>

#include "envsim/degraded_expert.h"
#include "envsim/environment.h"
#include "envsim/expert.h"
#include "envsim/external_spec.h"
#include "envsim/lunar_lander.h"
#include "envsim/lunar_lander_expert.h"
#include "envsim/quadrotor.h"
#include "envsim/quadrotor_expert.h"

namespace col::envsim {
namespace {

struct ExpertEntry {
  const char* name;
  std::function<std::unique_ptr<Expert>()> make;
};

struct EnvEntry {
  const char* name;
  std::vector<const char*> aliases;
  std::function<std::unique_ptr<Environment>()> make;
  std::vector<ExpertEntry> experts;
};

const std::vector<EnvEntry>& Registry() {
  static const std::vector<EnvEntry> kRegistry = {
      {kLunarLanderName,
       {kLunarLanderGymId},
       [] { return std::make_unique<LunarLander>(); },
       {{"heuristic", MakeLunarLanderExpert}}},
      {kLunarLanderSparseName,
       {},
       [] { return std::make_unique<LunarLander>(LunarLanderConfig{.sparse = true}); },
       {{"heuristic", MakeLunarLanderExpert}}},
      {kQuadrotorLandingName,
       {},
       [] { return MakeQuadrotorLanding(); },
       {{"heuristic", [] { return MakeQuadrotorExpert(); }}}},
  };
  return kRegistry;
}

const EnvEntry* Find(const std::string& name) {
  for (const EnvEntry& e : Registry()) {
    if (name == e.name) return &e;
    for (const char* alias : e.aliases) {
      if (name == alias) return &e;
    }
  }
  return nullptr;
}

std::string KnownNames() {
  std::string s;
  for (const EnvEntry& e : Registry()) {
    if (!s.empty()) s += ", ";
    s += e.name;
    for (const char* alias : e.aliases) s += std::string(" (") + alias + ")";
  }
  return s;
}

}  // namespace

Result<std::unique_ptr<Environment>> MakeEnvironment(const std::string& name) {
  const EnvEntry* e = Find(name);
  if (e == nullptr && IsExternalEnvName(name)) {
    return FailedPrecondition("environment '" + name +
                              "' is external: it steps outside col (run it with col.RemoteActor; "
                              "docs/python.md)");
  }
  if (e == nullptr) {
    return NotFound("unknown environment '" + name + "'; known: " + KnownNames());
  }
  return e->make();
}

Result<EnvironmentSpec> EnvironmentSpecFor(const std::string& name) {
  if (IsExternalEnvName(name) && Find(name) == nullptr) return ParseExternalEnvName(name);
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Environment> env, MakeEnvironment(name));
  return env->spec();
}

std::vector<EnvironmentSpec> ListEnvironments() {
  std::vector<EnvironmentSpec> specs;
  for (const EnvEntry& e : Registry()) specs.push_back(e.make()->spec());
  return specs;
}

Result<std::unique_ptr<Expert>> MakeExpert(const std::string& env_name, const std::string& expert,
                                           const ExpertQuality& quality) {
  const EnvEntry* e = Find(env_name);
  if (e == nullptr) {
    return NotFound("unknown environment '" + env_name + "'; known: " + KnownNames());
  }
  COL_RETURN_IF_ERROR(CheckExpertQuality(quality));
  std::string known;
  for (const ExpertEntry& x : e->experts) {
    if (expert != x.name) {
      known += (known.empty() ? "" : ", ") + std::string(x.name);
      continue;
    }
    std::unique_ptr<Expert> made = x.make();
    if (quality.noise == 0.0f && quality.sluggish == 0.0f) return made;
    const EnvironmentSpec spec = e->make()->spec();
    return std::unique_ptr<Expert>(std::make_unique<DegradedExpert>(
        std::move(made), quality, spec.action_low, spec.action_high));
  }
  return NotFound("environment " + std::string(e->name) + " has no expert '" + expert +
                  "'; it has: " + (known.empty() ? "none" : known));
}

}  // namespace col::envsim
