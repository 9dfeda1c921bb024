#include "learner/dapg/gae.h"

#include <cmath>
#include <string>

namespace col::learner {

Result<std::vector<Episode>> SplitEpisodes(const std::vector<uint8_t>& terminal,
                                           const std::vector<uint8_t>& truncated) {
  COL_CHECK(terminal.size() == truncated.size());
  std::vector<Episode> out;
  int begin = 0;
  const int n = static_cast<int>(terminal.size());
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    if (terminal[ui] == 0 && truncated[ui] == 0) continue;
    out.push_back(Episode{.begin = begin, .end = i + 1, .terminal = terminal[ui] != 0});
    begin = i + 1;
  }
  if (begin != n) {
    return InvalidArgument("batch: the last " + std::to_string(n - begin) +
                           " transitions end no episode: DAPG trains on complete trajectories");
  }
  return out;
}

Advantages ComputeGae(const Eigen::VectorXd& rewards, const Eigen::VectorXd& values,
                      const std::vector<Episode>& episodes, double gamma, double lambda) {
  COL_CHECK(rewards.size() == values.size());
  Advantages a;
  a.advantage = Eigen::VectorXd::Zero(rewards.size());
  a.returns = Eigen::VectorXd::Zero(rewards.size());
  for (const Episode& e : episodes) {
    COL_CHECK(e.begin < e.end && e.end <= rewards.size());
    double next_value = e.terminal ? 0.0 : values[e.end - 1];
    double ret = 0.0, gae = 0.0;
    for (int t = e.end - 1; t >= e.begin; --t) {
      ret = rewards[t] + gamma * ret;
      const double td = rewards[t] + gamma * next_value - values[t];
      gae = td + gamma * lambda * gae;
      a.returns[t] = ret;
      a.advantage[t] = gae;
      next_value = values[t];
    }
  }
  return a;
}

Eigen::VectorXd Whiten(const Eigen::VectorXd& x) {
  if (x.size() == 0) return x;
  const double mean = x.mean();
  const double std = std::sqrt((x.array() - mean).square().mean());
  return (x.array() - mean) / (std + 1e-6);
}

}  // namespace col::learner
