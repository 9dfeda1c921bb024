#include "envsim/tools/command.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>

namespace col::envsim {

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
