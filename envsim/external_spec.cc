#include "envsim/external_spec.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>
#include <vector>

namespace col::envsim {
namespace {

std::vector<std::string_view> Split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  for (;;) {
    const size_t at = s.find(sep, start);
    parts.push_back(s.substr(start, at == std::string_view::npos ? at : at - start));
    if (at == std::string_view::npos) return parts;
    start = at + 1;
  }
}

Result<int> ParseInt(std::string_view v, const std::string& what) {
  int out = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  if (ec != std::errc() || end != v.data() + v.size()) {
    return InvalidArgument(what + ": '" + std::string(v) + "' is not an integer");
  }
  return out;
}

Result<std::vector<float>> ParseFloats(std::string_view v, const std::string& what) {
  std::vector<float> out;
  for (std::string_view p : Split(v, ',')) {
    float f = 0;
    const auto [end, ec] = std::from_chars(p.data(), p.data() + p.size(), f);
    if (ec != std::errc() || end != p.data() + p.size() || !std::isfinite(f)) {
      return InvalidArgument(what + ": '" + std::string(p) + "' is not a finite number");
    }
    out.push_back(f);
  }
  return out;
}

// The shortest text that reads back as the same float.
std::string Float(float f) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, f);
  return ec == std::errc() ? std::string(buf, end) : "nan";
}

std::string Floats(const std::vector<float>& v) {
  bool same = true;
  for (float f : v) same = same && f == v.front();
  if (same && !v.empty()) return Float(v.front());
  std::string s;
  for (float f : v) {
    if (!s.empty()) s += ',';
    s += Float(f);
  }
  return s;
}

}  // namespace

bool IsExternalEnvName(const std::string& name) { return name.starts_with(kExternalPrefix); }

Result<EnvironmentSpec> ParseExternalEnvName(const std::string& name) {
  const std::string where = "external environment '" + name + "'";
  if (!IsExternalEnvName(name)) return InvalidArgument(where + ": does not start with external:");
  const std::vector<std::string_view> parts =
      Split(std::string_view(name).substr(sizeof(kExternalPrefix) - 1), ':');
  if (parts.front().empty()) return InvalidArgument(where + ": the label is empty");
  int obs = -1, act = -1, steps = -1;
  std::vector<float> low, high;
  for (size_t i = 1; i < parts.size(); ++i) {
    const size_t eq = parts[i].find('=');
    if (eq == std::string_view::npos) {
      return InvalidArgument(where + ": '" + std::string(parts[i]) + "' is not key=value");
    }
    const std::string key(parts[i].substr(0, eq));
    const std::string_view value = parts[i].substr(eq + 1);
    const std::string what = where + ": " + key;
    if (key == "obs") {
      COL_ASSIGN_OR_RETURN(obs, ParseInt(value, what));
    } else if (key == "act") {
      COL_ASSIGN_OR_RETURN(act, ParseInt(value, what));
    } else if (key == "steps") {
      COL_ASSIGN_OR_RETURN(steps, ParseInt(value, what));
    } else if (key == "low") {
      COL_ASSIGN_OR_RETURN(low, ParseFloats(value, what));
    } else if (key == "high") {
      COL_ASSIGN_OR_RETURN(high, ParseFloats(value, what));
    } else {
      return InvalidArgument(where + ": unknown key '" + key +
                             "' (keys: obs, act, low, high, steps)");
    }
  }
  if (obs < 0 || act < 0 || steps < 0 || low.empty() || high.empty()) {
    return InvalidArgument(where + ": needs obs=, act=, low=, high= and steps=");
  }
  if (steps < 1) return InvalidArgument(where + ": steps must be >= 1");
  if (act >= 1 && low.size() == 1) low.assign(static_cast<size_t>(act), low.front());
  if (act >= 1 && high.size() == 1) high.assign(static_cast<size_t>(act), high.front());
  EnvSpec p;
  p.set_name(name);
  p.set_obs_dim(static_cast<uint32_t>(std::max(obs, 0)));
  p.set_action_dim(static_cast<uint32_t>(std::max(act, 0)));
  for (float v : low) p.add_action_low(v);
  for (float v : high) p.add_action_high(v);
  p.set_max_episode_steps(static_cast<uint32_t>(steps));
  return EnvironmentSpec::FromProto(p);
}

Result<std::string> ExternalEnvName(const std::string& label, int obs_dim, int action_dim,
                                    const std::vector<float>& low, const std::vector<float>& high,
                                    int max_episode_steps) {
  if (label.empty() || label.find(':') != std::string::npos) {
    return InvalidArgument("external environment label '" + label +
                           "': must be non-empty and hold no ':'");
  }
  // Appended piece by piece: GCC 12 warns (-Wrestrict) on long operator+ chains.
  std::string name = kExternalPrefix;
  for (const std::string& piece :
       {label, std::string(":obs="), std::to_string(obs_dim), std::string(":act="),
        std::to_string(action_dim), std::string(":low="), Floats(low), std::string(":high="),
        Floats(high), std::string(":steps="), std::to_string(max_episode_steps)}) {
    name += piece;
  }
  COL_ASSIGN_OR_RETURN(const EnvironmentSpec spec, ParseExternalEnvName(name));
  if (spec.action_low != low || spec.action_high != high) {
    return InvalidArgument("external environment '" + label + "': bounds do not round-trip");
  }
  return name;
}

}  // namespace col::envsim
