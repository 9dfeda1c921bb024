// col-env reset-info: what each reset drew (terrain heights, smoothed terrain,
// initial force) for lunar lander seeds, as a CSV to compare with gym's reference.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "envsim/environment.h"
#include "envsim/lunar_lander.h"
#include "envsim/tools/command.h"
#include "idl/base/main_runner.h"

namespace col::envsim {
namespace {

struct ResetInfoOptions {
  std::string env = "lunar-lander-continuous";  // a lunar lander variant
  std::string seeds = "0-99";                   // seeds to reset with
  std::string out;                              // CSV path
};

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

}  // namespace

Command AddResetInfoCommand(CLI::App& app) {
  auto o = std::make_shared<ResetInfoOptions>();
  CLI::App* reset_info = app.add_subcommand("reset-info", "dump terrain and initial force");
  reset_info->add_option("--env", o->env, "lunar lander variant");
  reset_info->add_option("--seeds", o->seeds, "seeds: A-B, N, comma-separated");
  reset_info->add_option("--out", o->out, "CSV output")->required();
  return {reset_info, [o] { return RunResetInfo(*o); }};
}

}  // namespace col::envsim
