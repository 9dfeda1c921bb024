// col-env: the environments from the command line. `list` the registry, `rollout`
// a policy over seeds to a CSV, `reset-info` dumps what reset drew (to compare with
// gym's reference), `bench` measures steps per second, `record` writes expert
// demonstrations and `inspect` summarises a demonstration file.
// Exit codes as idl/base/main_runner.h: 0 ok, 1 a runtime failure, 2 bad flags.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "envsim/degraded_expert.h"
#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/environment_batch.h"
#include "envsim/expert.h"
#include "envsim/gym_rng.h"
#include "envsim/lunar_lander.h"
#include "idl/base/log.h"
#include "idl/base/main_runner.h"
#include "idl/base/status.h"

namespace col::envsim {
namespace {

struct RolloutOptions {
  std::string env = "lunar-lander-continuous";  // registry name or gym id
  std::string policy = "heuristic";             // heuristic | random | zero | constant:A,B
  std::string seeds = "0-9";                    // "A-B" ranges and single seeds, comma-separated
  ExpertQuality quality;                        // noise / sluggish applied to the policy
  std::string out;                              // CSV path (seed,return,length,end); empty: none
};

struct ResetInfoOptions {
  std::string env = "lunar-lander-continuous";  // a lunar lander variant
  std::string seeds = "0-99";                   // seeds to reset with
  std::string out;                              // CSV path
};

struct BenchOptions {
  std::string env = "lunar-lander-continuous";  // registry name
  int batch = 1;                                // envs stepped together (EnvironmentBatch if > 1)
  double seconds = 3.0;                         // how long to measure
};

struct RecordOptions {
  std::string env = "lunar-lander-continuous";  // registry name
  std::string expert = "heuristic";             // expert name
  ExpertQuality quality;                        // degradation of the expert
  int episodes = 20;                            // number of episodes
  uint64_t seed = 0;                            // first seed; episodes use seed, seed+1, ...
  std::string out = "demos.pb";                 // demonstration file path
};

// Parses "0-199" / "3" / "0-9,20-29" into a seed list.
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

Result<std::unique_ptr<Expert>> MakePolicy(const std::string& name, const EnvironmentSpec& spec,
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

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

// Creates the folders above an output file, as the other col tools do for
// their --out folders; a file name without folders needs nothing.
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

Status RunList() {
  std::printf("%-34s %7s %10s %9s  %s\n", "name", "obs_dim", "action_dim", "max_steps",
              "action bounds");
  for (const EnvironmentSpec& s : ListEnvironments()) {
    std::string bounds;
    for (int i = 0; i < s.action_dim; ++i) {
      char cell[64];
      std::snprintf(cell, sizeof(cell), "%s[%g,%g]", i ? " " : "", s.action_low[i],
                    s.action_high[i]);
      bounds += cell;
    }
    std::printf("%-34s %7d %10d %9d  %s\n", s.name.c_str(), s.obs_dim, s.action_dim,
                s.max_episode_steps, bounds.c_str());
  }
  return Status::Ok();
}

Status RunRollout(const RolloutOptions& o) {
  COL_ASSIGN_OR_RETURN(const std::vector<uint64_t> seeds, ParseSeeds(o.seeds));
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Environment> env, FlagValueError(MakeEnvironment(o.env)));
  const EnvironmentSpec spec = env->spec();
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Expert> policy, MakePolicy(o.policy, spec, o.quality));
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

Status RunResetInfo(const ResetInfoOptions& o) {
  COL_ASSIGN_OR_RETURN(const std::vector<uint64_t> seeds, ParseSeeds(o.seeds));
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Environment> env, FlagValueError(MakeEnvironment(o.env)));
  auto* lander = dynamic_cast<LunarLander*>(env.get());
  if (lander == nullptr) {
    return InvalidArgument("--env " + o.env + ": reset-info is only defined for the lunar lander");
  }
  COL_RETURN_IF_ERROR(CreateParentDirs(o.out));
  std::FILE* out = std::fopen(o.out.c_str(), "w");
  if (out == nullptr) return NotFound("--out " + o.out + ": cannot open for writing");
  std::fprintf(out, "seed");
  for (int i = 0; i < 12; ++i) std::fprintf(out, ",height_raw_%d", i);
  for (int i = 0; i < 11; ++i) std::fprintf(out, ",smooth_y_%d", i);
  std::fprintf(out, ",force_x,force_y\n");
  std::vector<float> obs(lander->spec().obs_dim);
  for (uint64_t seed : seeds) {
    lander->Reset(seed, obs);
    const LunarLanderResetInfo& info = lander->reset_info();
    std::fprintf(out, "%llu", static_cast<unsigned long long>(seed));
    for (double h : info.height_raw) std::fprintf(out, ",%.17g", h);
    for (double y : info.smooth_y) std::fprintf(out, ",%.17g", y);
    std::fprintf(out, ",%.17g,%.17g\n", info.force_x, info.force_y);
  }
  if (std::fclose(out) != 0) return DataLoss("--out " + o.out + ": write failed");
  std::printf("wrote %zu rows to %s\n", seeds.size(), o.out.c_str());
  return Status::Ok();
}

Status RunBench(const BenchOptions& o) {
  if (o.batch < 1) return InvalidArgument("--batch " + std::to_string(o.batch) + " must be >= 1");
  if (!(o.seconds > 0)) return InvalidArgument("--seconds must be > 0");
  COL_ASSIGN_OR_RETURN(
      std::unique_ptr<EnvironmentBatch> batch,
      FlagValueError(EnvironmentBatch::Make(o.env, {.num_envs = o.batch, .first_seed = 0})));
  const EnvironmentSpec& spec = batch->spec();
  // Actions drawn before timing: uniform in the bounds, as the random reference policy.
  NumpyRandomState rng = NumpyRandomState::FromLegacySeed(0);
  constexpr int kActionRows = 4096;
  std::vector<float> actions(static_cast<size_t>(kActionRows) * o.batch * spec.action_dim);
  for (size_t i = 0; i < actions.size(); ++i) {
    const int d = static_cast<int>(i % spec.action_dim);
    actions[i] = static_cast<float>(rng.Uniform(spec.action_low[d], spec.action_high[d]));
  }
  const size_t row = static_cast<size_t>(o.batch) * spec.action_dim;
  int64_t steps = 0, episodes = 0;
  // The figure is per CPU-second of this process (one core), so other processes
  // sharing the machine do not dilute it; wall-clock throughput is printed too.
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  const auto deadline = t0 + std::chrono::duration<double>(o.seconds);
  auto now = t0;
  for (int64_t t = 0; now < deadline; ++t) {
    batch->Step(std::span<const float>(actions).subspan((t % kActionRows) * row, row));
    steps += o.batch;
    for (const BatchStepInfo& info : batch->infos()) episodes += info.reset;
    if ((t & 63) == 0) now = std::chrono::steady_clock::now();
  }
  const double secs = Seconds(std::chrono::steady_clock::now() - t0);
  const double cpu_secs = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf(
      "env=%s batch=%d wall_s=%.2f cpu_s=%.2f steps=%lld episodes=%lld "
      "wall_steps_per_s=%.0f\n",
      spec.name.c_str(), o.batch, secs, cpu_secs, static_cast<long long>(steps),
      static_cast<long long>(episodes), steps / secs);
  std::printf("steps_per_s=%.0f\n", steps / std::max(cpu_secs, 1e-9));
  return Status::Ok();
}

Status RunRecord(const RecordOptions& o, const std::string& command_line) {
  if (o.episodes < 1) {
    return InvalidArgument("--episodes " + std::to_string(o.episodes) + " must be >= 1");
  }
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Environment> env, FlagValueError(MakeEnvironment(o.env)));
  COL_ASSIGN_OR_RETURN(std::unique_ptr<Expert> expert,
                       FlagValueError(MakeExpert(env->spec().name, o.expert, o.quality)));
  COL_RETURN_IF_ERROR(CreateParentDirs(o.out));
  DemoFileHeader header;
  *header.mutable_env() = env->spec().ToProto();
  header.set_source(DEMO_SOURCE_SCRIPTED);
  header.set_expert(o.expert);
  header.set_expert_noise(o.quality.noise);
  header.set_expert_sluggish(o.quality.sluggish);
  header.set_col_version(COL_VERSION);
  header.set_created_time(static_cast<double>(std::time(nullptr)));
  header.set_note(command_line);
  std::vector<DemoEpisode> episodes;
  double total_return = 0;
  int64_t steps = 0;
  for (int i = 0; i < o.episodes; ++i) {
    const uint64_t seed = o.seed + static_cast<uint64_t>(i);
    COL_ASSIGN_OR_RETURN(DemoEpisode ep, RecordEpisode(*env, *expert, seed));
    header.add_seeds(seed);
    total_return += ep.episode_return();
    steps += ep.num_steps();
    episodes.push_back(std::move(ep));
  }
  COL_RETURN_IF_ERROR(WriteDemoFile(o.out, header, episodes));
  std::printf("wrote %d episodes, %lld steps, mean return %.3f to %s\n", o.episodes,
              static_cast<long long>(steps), total_return / o.episodes, o.out.c_str());
  return Status::Ok();
}

Status RunInspect(const std::string& path) {
  COL_ASSIGN_OR_RETURN(const DemoFile file, ReadDemoFile(path));
  const DemoFileHeader& h = file.header;
  std::printf("file=%s format=%s col_version=%s created_time=%.0f\n", path.c_str(),
              h.format().c_str(), h.col_version().c_str(), h.created_time());
  std::printf("env=%s obs_dim=%u action_dim=%u max_episode_steps=%u\n", h.env().name().c_str(),
              h.env().obs_dim(), h.env().action_dim(), h.env().max_episode_steps());
  std::printf("source=%s expert=%s noise=%g sluggish=%g num_episodes=%u\n",
              DemoSource_Name(h.source()).c_str(), h.expert().c_str(), h.expert_noise(),
              h.expert_sluggish(), h.num_episodes());
  if (!h.note().empty()) std::printf("note=%s\n", h.note().c_str());
  std::printf("episode,seed,return,length,end\n");
  double total_return = 0;
  int64_t steps = 0;
  int landed = 0;
  for (size_t i = 0; i < file.episodes.size(); ++i) {
    const DemoEpisode& e = file.episodes[i];
    std::printf("%zu,%llu,%.3f,%u,%s\n", i, static_cast<unsigned long long>(e.seed()),
                e.episode_return(), e.num_steps(), EndReasonName(e.end()));
    total_return += e.episode_return();
    steps += e.num_steps();
    landed += e.end() == END_LANDED;
  }
  const size_t n = file.episodes.size();
  std::printf("total: episodes=%zu steps=%lld mean_return=%.3f landed=%d\n", n,
              static_cast<long long>(steps), n ? total_return / n : 0.0, landed);
  if (file.truncated) std::printf("warning: %s\n", file.warning.c_str());
  return Status::Ok();
}

void AddQualityFlags(CLI::App* cmd, ExpertQuality* q) {
  cmd->add_option("--noise", q->noise, "std of Gaussian action noise")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--sluggish", q->sluggish, "probability of repeating the previous action")
      ->check(CLI::Range(0.0, 1.0));
}

int Main(int argc, char** argv) {
  CLI::App app{"col-env: environments, experts and demonstrations of col"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "log level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));

  app.add_subcommand("list", "list the registered environments");

  RolloutOptions ro;
  CLI::App* rollout = app.add_subcommand("rollout", "run a policy over seeds, write a CSV");
  rollout->add_option("--env", ro.env, "environment name or gym id")->required();
  rollout->add_option("--policy", ro.policy, "heuristic | random | zero | constant:A,B");
  rollout->add_option("--seeds", ro.seeds, "seeds: A-B, N, comma-separated");
  AddQualityFlags(rollout, &ro.quality);
  rollout->add_option("--out", ro.out, "CSV output: seed,return,length,end");

  ResetInfoOptions ri;
  CLI::App* reset_info = app.add_subcommand("reset-info", "dump terrain and initial force");
  reset_info->add_option("--env", ri.env, "lunar lander variant");
  reset_info->add_option("--seeds", ri.seeds, "seeds: A-B, N, comma-separated");
  reset_info->add_option("--out", ri.out, "CSV output")->required();

  BenchOptions bo;
  CLI::App* bench = app.add_subcommand("bench", "measure environment steps per second");
  bench->add_option("--env", bo.env, "environment name")->required();
  bench->add_option("--batch", bo.batch, "environments stepped together")
      ->check(CLI::Range(1, 4096));
  bench->add_option("--seconds", bo.seconds, "measuring time")->check(CLI::PositiveNumber);

  RecordOptions rec;
  CLI::App* record = app.add_subcommand("record", "record expert demonstrations to a file");
  record->add_option("--env", rec.env, "environment name")->required();
  record->add_option("--expert", rec.expert, "expert name (heuristic)");
  AddQualityFlags(record, &rec.quality);
  record->add_option("--episodes", rec.episodes, "number of episodes")->check(CLI::PositiveNumber);
  record->add_option("--seed", rec.seed, "first seed");
  record->add_option("--out", rec.out, "demonstration file")->required();

  std::string inspect_path;
  CLI::App* inspect = app.add_subcommand("inspect", "summarise a demonstration file");
  inspect->add_option("file", inspect_path, "demonstration file")->required();

  return RunMain("col-env", app, argc, argv, [&]() -> Status {
    COL_RETURN_IF_ERROR(SetupLogging("col-env", log_level));
    std::string command_line;
    for (int i = 0; i < argc; ++i) {
      if (i > 0) command_line.push_back(' ');
      command_line.append(argv[i]);
    }
    if (app.got_subcommand("list")) return RunList();
    if (rollout->parsed()) return RunRollout(ro);
    if (reset_info->parsed()) return RunResetInfo(ri);
    if (bench->parsed()) return RunBench(bo);
    if (record->parsed()) return RunRecord(rec, command_line);
    if (inspect->parsed()) return RunInspect(inspect_path);
    return InvalidArgument("no subcommand");  // require_subcommand(1) rules it out
  });
}

}  // namespace
}  // namespace col::envsim

int main(int argc, char** argv) { return col::envsim::Main(argc, argv); }
