// col-env inspect: a demonstration file's header and one line per episode.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "envsim/demo_file.h"
#include "envsim/tools/command.h"

namespace col::envsim {
namespace {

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
  if (!file.warning.empty()) std::printf("warning: %s\n", file.warning.c_str());
  return Status::Ok();
}

}  // namespace

Command AddInspectCommand(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* inspect = app.add_subcommand("inspect", "summarise a demonstration file");
  inspect->add_option("file", *path, "demonstration file")->required();
  return {inspect, [path] { return RunInspect(*path); }};
}

}  // namespace col::envsim
