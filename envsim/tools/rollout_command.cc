// col-env rollout: runs a policy (a scripted expert, random, zero or a constant
// action) over seeds and prints the return statistics; --out writes one CSV row per seed.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "envsim/environment.h"
#include "envsim/tools/command.h"
#include "idl/base/main_runner.h"

namespace col::envsim {
namespace {

struct RolloutOptions {
  std::string env = "lunar-lander-continuous";  // registry name or gym id
  std::string policy = "heuristic";             // heuristic | random | zero | constant:A,B
  std::string seeds = "0-9";                    // "A-B" ranges and single seeds, comma-separated
  ExpertQuality quality;                        // noise / sluggish applied to the policy
  std::string out;                              // CSV path (seed,return,length,end); empty: none
};

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

Status RunRollout(const RolloutOptions& o) {
  COL_ASSIGN_OR_RETURN(const std::vector<uint64_t> seeds, ParseSeeds(o.seeds));
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Environment> env, FlagValueError(MakeEnvironment(o.env)));
  const EnvironmentSpec spec = env->spec();
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Expert> policy,
                       MakeScriptedPolicy(o.policy, spec, o.quality));
  std::FILE* out = nullptr;
  if (!o.out.empty()) {
    COL_RETURN_IF_ERROR(CreateParentDirs(o.out));
    out = std::fopen(o.out.c_str(), "w");
    if (out == nullptr) return NotFound("--out " + o.out + ": cannot open for writing");
    std::fprintf(out, "seed,return,length,end\n");
  }
  std::vector<float> obs(spec.obs_dim), action(spec.action_dim);
  std::vector<double> returns;
  int landed = 0;
  int64_t total_steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (uint64_t seed : seeds) {
    env->Reset(seed, obs);
    policy->Reset(seed);
    double ret = 0.0;
    int length = 0;
    StepResult r;
    do {
      policy->Act(obs, action);
      r = env->Step(action, obs);
      ret += r.reward;
      ++length;
    } while (!r.terminated && !r.truncated);
    returns.push_back(ret);
    landed += r.end == END_LANDED;
    total_steps += length;
    if (out)
      std::fprintf(out, "%llu,%.10g,%d,%s\n", static_cast<unsigned long long>(seed), ret, length,
                   EndReasonName(r.end));
    spdlog::debug("seed {}: return {:.2f} length {} {}", seed, ret, length, EndReasonName(r.end));
  }
  const double secs = Seconds(std::chrono::steady_clock::now() - t0);
  if (out && std::fclose(out) != 0) return DataLoss("--out " + o.out + ": write failed");
  const double n = static_cast<double>(returns.size());
  double mean = 0, var = 0;
  for (double v : returns) mean += v;
  mean /= n;
  for (double v : returns) var += (v - mean) * (v - mean);
  const double std = returns.size() > 1 ? std::sqrt(var / (n - 1)) : 0.0;
  std::vector<double> sorted = returns;
  std::sort(sorted.begin(), sorted.end());
  const size_t m = sorted.size() / 2;
  const double median = sorted.size() % 2 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  std::printf("env=%s policy=%s episodes=%zu noise=%g sluggish=%g\n", spec.name.c_str(),
              o.policy.c_str(), returns.size(), o.quality.noise, o.quality.sluggish);
  std::printf("mean=%.3f std=%.3f median=%.3f landed=%.3f steps=%lld steps_per_s=%.0f\n", mean, std,
              median, landed / n, static_cast<long long>(total_steps),
              total_steps / std::max(secs, 1e-9));
  return Status::Ok();
}

}  // namespace

Command AddRolloutCommand(CLI::App& app) {
  auto o = std::make_shared<RolloutOptions>();
  CLI::App* rollout = app.add_subcommand("rollout", "run a policy over seeds, write a CSV");
  rollout->add_option("--env", o->env, "environment name or gym id")->required();
  rollout->add_option("--policy", o->policy, "heuristic | random | zero | constant:A,B");
  rollout->add_option("--seeds", o->seeds, "seeds: A-B, N, comma-separated");
  AddQualityFlags(rollout, &o->quality);
  rollout->add_option("--out", o->out, "CSV output: seed,return,length,end");
  return {rollout, [o] { return RunRollout(*o); }};
}

}  // namespace col::envsim
