#include "idl/base/toml_config.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <CLI/CLI.hpp>
#include <array>
#include <charconv>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>

namespace col {
namespace {

std::string Where(const std::string& file, const toml::source_region& at) {
  return fmt::format("{}:{}:{}", file, at.begin.line, at.begin.column);
}

std::string DoubleText(double v) {
  std::array<char, 32> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return ec == std::errc() ? std::string(buf.data(), end) : fmt::format("{}", v);
}

// The text CLI11 converts to the option's type, or nullopt for a node that is not a scalar.
std::optional<std::string> ScalarText(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return *node.value<std::string>();
    case toml::node_type::integer:
      return std::to_string(*node.value<int64_t>());
    case toml::node_type::floating_point:
      return DoubleText(*node.value<double>());
    case toml::node_type::boolean:
      return *node.value<bool>() ? "true" : "false";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time: {
      std::ostringstream s;
      node.visit([&](const auto& v) { s << v; });
      return s.str();
    }
    default:
      return std::nullopt;
  }
}

// CLI11's config reader, with TOML parsed by toml++: the same items CLI11's own reader
// makes ("++" / "--" open and close a subcommand's table), from a strict parse.
class TomlFormatter : public CLI::ConfigTOML {
 public:
  explicit TomlFormatter(const CLI::Option* file_option) : file_option_(file_option) {}

  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    const std::string file = file_option_ != nullptr && file_option_->count() > 0
                                 ? file_option_->results().back()
                                 : std::string("config");
    const std::string text{std::istreambuf_iterator<char>(input), std::istreambuf_iterator<char>()};
    toml::table root;
    try {
      root = toml::parse(text, file);
    } catch (const toml::parse_error& e) {
      throw CLI::ConfigError(
          fmt::format("{}: not valid TOML: {}", Where(file, e.source()), e.description()));
    }
    std::vector<CLI::ConfigItem> result;
    // Keys first, then one table per subcommand (TOML puts a table's keys after its header).
    for (const auto& [key, node] : root) {
      if (!node.is_table()) Add(file, {}, std::string(key.str()), node, &result);
    }
    for (const auto& [key, node] : root) {
      if (!node.is_table()) continue;
      const std::vector<std::string> parents{std::string(key.str())};
      result.push_back({parents, "++", {}});
      for (const auto& [sub_key, sub_node] : *node.as_table()) {
        if (sub_node.is_table()) {
          throw CLI::ConfigError(fmt::format("{}: [{}.{}]: nested tables are not options here",
                                             Where(file, sub_node.source()), key.str(),
                                             sub_key.str()));
        }
        Add(file, parents, std::string(sub_key.str()), sub_node, &result);
      }
      result.push_back({parents, "--", {}});
    }
    return result;
  }

 private:
  static void Add(const std::string& file, const std::vector<std::string>& parents,
                  std::string name, const toml::node& node, std::vector<CLI::ConfigItem>* out) {
    CLI::ConfigItem item{parents, std::move(name), {}};
    if (const toml::array* array = node.as_array()) {
      for (const toml::node& element : *array) {
        std::optional<std::string> text = ScalarText(element);
        if (!text) {
          throw CLI::ConfigError(
              fmt::format("{}: {}: an array of arrays or tables is not an option",
                          Where(file, element.source()), item.name));
        }
        item.inputs.push_back(std::move(*text));
      }
    } else {
      std::optional<std::string> text = ScalarText(node);
      if (!text) {
        throw CLI::ConfigError(fmt::format("{}: {}: not a value an option takes",
                                           Where(file, node.source()), item.name));
      }
      item.inputs.push_back(std::move(*text));
    }
    out->push_back(std::move(item));
  }

  const CLI::Option* file_option_;
};

}  // namespace

void SetTomlConfig(CLI::App& app, const std::string& flag, const std::string& help) {
  CLI::Option* option = app.set_config(flag, "", help);
  app.config_formatter(std::make_shared<TomlFormatter>(option));
}

}  // namespace col
