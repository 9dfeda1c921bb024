// col-env list: the registered environments, their dimensions and action bounds.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "envsim/environment.h"
#include "envsim/tools/command.h"

namespace col::envsim {
namespace {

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

}  // namespace

Command AddListCommand(CLI::App& app) {
  return {app.add_subcommand("list", "list the registered environments"), RunList};
}

}  // namespace col::envsim
