// TOML config files for CLI11 apps: `--config FILE` parsed as real TOML (toml++), not CLI11's
// lenient INI reader, which took `reward_scale = [0.01` as 0 and an unclosed quote as part of a
// value. Keys are the app's long flag names; a table `[name]` holds the options of the
// subcommand `name` (one level). A syntax error, a nested table or a value that is not a
// scalar or an array of scalars throws CLI::ConfigError naming the file, line and column, so
// RunMain exits 2 with that message.
//
// Thread-safety: configuration of one CLI::App, on the thread that parses it.
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace col {

// Adds the config-file option `flag` (e.g. "--config", no default file) to `app` and makes
// it read TOML. Call once per app, before app.parse().
void SetTomlConfig(CLI::App& app, const std::string& flag, const std::string& help);

}  // namespace col
