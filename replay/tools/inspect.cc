#include "replay/tools/inspect.h"

#include <fmt/format.h>

#include <set>
#include <tuple>

#include "replay/checkpoint.h"

namespace col::replay {

Result<CheckpointSummary> SummarizeCheckpoint(const std::string& path) {
  COL_ASSIGN_OR_RETURN(ReplayCheckpoint c, ReadCheckpoint(path));
  CheckpointSummary s;
  s.env = c.env().name();
  s.expert_rows = static_cast<uint64_t>(c.expert().item_id_size());
  s.agent_rows = static_cast<uint64_t>(c.agent().item_id_size());
  s.inserts_total = c.inserts_total();
  for (const auto& [reason, n] : c.rejected()) s.rejected[reason] = n;
  const TransitionBlock& a = c.agent();
  const size_t od = c.env().obs_dim(), ad = c.env().action_dim();
  std::set<std::tuple<uint32_t, uint64_t, std::string>> seen;
  for (int i = 0; i < a.item_id_size(); ++i) {
    const auto row = static_cast<size_t>(i);
    std::string key(reinterpret_cast<const char*>(a.obs().data() + row * od), od * sizeof(float));
    key.append(reinterpret_cast<const char*>(a.action().data() + row * ad), ad * sizeof(float));
    if (!seen.emplace(a.actor_id(i), a.episode_id(i), std::move(key)).second) {
      ++s.agent_duplicate_rows;
    }
  }
  return s;
}

std::string FormatSummary(const CheckpointSummary& s) {
  std::string out = fmt::format(
      "env={} expert_rows={} agent_rows={} inserts_total={} "
      "agent_duplicate_rows={}",
      s.env, s.expert_rows, s.agent_rows, s.inserts_total, s.agent_duplicate_rows);
  for (const auto& [reason, n] : s.rejected) out += fmt::format(" rejected_{}={}", reason, n);
  return out;
}

}  // namespace col::replay
