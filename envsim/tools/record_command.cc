// col-env record: runs a scripted expert (optionally degraded) over consecutive
// seeds and writes the episodes to a demonstration file.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "envsim/expert.h"
#include "envsim/tools/command.h"
#include "idl/base/main_runner.h"

namespace col::envsim {
namespace {

struct RecordOptions {
  std::string env = "lunar-lander-continuous";  // registry name
  std::string expert = "heuristic";             // expert name
  ExpertQuality quality;                        // degradation of the expert
  int episodes = 20;                            // number of episodes
  uint64_t seed = 0;                            // first seed; episodes use seed, seed+1, ...
  std::string out = "demos.pb";                 // demonstration file path
};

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

}  // namespace

Command AddRecordCommand(CLI::App& app, const std::string* command_line) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* record = app.add_subcommand("record", "record expert demonstrations to a file");
  record->add_option("--env", o->env, "environment name")->required();
  record->add_option("--expert", o->expert, "expert name (heuristic)");
  AddQualityFlags(record, &o->quality);
  record->add_option("--episodes", o->episodes, "number of episodes")->check(CLI::PositiveNumber);
  record->add_option("--seed", o->seed, "first seed");
  record->add_option("--out", o->out, "demonstration file")->required();
  return {record, [o, command_line] { return RunRecord(*o, *command_line); }};
}

}  // namespace col::envsim
