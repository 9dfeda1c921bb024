// Helpers for the replay tests: chunks whose values encode where they came
// from, so a sampled row can be checked against what was inserted.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>

#include "replay/synthetic.h"
#include "replay/table.h"

namespace col::replay::testing {

// Row k of the chunk (global index first + k): obs[j] = index + j / 100,
// action = (index, -index) / 1e6, reward = index, next_obs = obs + 0.5.
// obs_dim 8, action_dim 2 (LanderSpec).
inline TransitionChunk IndexedChunk(uint32_t steps, uint64_t first, uint32_t actor_id = 0,
                                    uint64_t sequence = 0) {
  const EnvSpec env = LanderSpec();
  TransitionChunk c;
  c.set_actor_id(actor_id);
  *c.mutable_env() = env;
  c.set_episode_id(first);
  c.set_sequence(sequence);
  c.set_policy_version(7);
  c.set_num_steps(steps);
  for (uint32_t k = 0; k < steps; ++k) {
    const auto index = static_cast<float>(first + k);
    for (uint32_t j = 0; j < env.obs_dim(); ++j) c.add_obs(index + static_cast<float>(j) / 100);
    c.add_action(index / 1e6f);
    c.add_action(-index / 1e6f);
    c.add_reward(index);
    for (uint32_t j = 0; j < env.obs_dim(); ++j) {
      c.add_next_obs(index + static_cast<float>(j) / 100 + 0.5f);
    }
    c.add_terminal(false);
    c.add_truncated(false);
  }
  return c;
}

// A demonstrated episode with the same encoding, rewards negative: -(index + 1).
inline DemoEpisode IndexedEpisode(uint32_t steps, uint64_t first) {
  TransitionChunk c = IndexedChunk(steps, first);
  DemoEpisode e;
  e.set_seed(first);
  e.set_num_steps(steps);
  *e.mutable_obs() = c.obs();
  *e.mutable_action() = c.action();
  for (uint32_t k = 0; k < steps; ++k) e.add_reward(-static_cast<float>(first + k + 1));
  *e.mutable_next_obs() = c.next_obs();
  *e.mutable_terminal() = c.terminal();
  *e.mutable_truncated() = c.truncated();
  e.mutable_terminal()->Set(static_cast<int>(steps) - 1, true);
  return e;
}

// A table config with no rate limit beyond one stored item.
inline ReplayTableConfig OpenConfig(const std::string& selector, int64_t capacity) {
  ReplayTableConfig c;
  c.agent_capacity = capacity;
  c.selector.name = selector;
  c.rate_limiter = RateLimiterConfig::MinSize(1);
  return c;
}

inline std::unique_ptr<ReplayTable> MakeTable(const ReplayTableConfig& config) {
  auto t = ReplayTable::Create(LanderSpec(), config);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return std::move(t).value();
}

// Checks that every row of `b` is internally consistent with the encoding above.
inline void ExpectRowsConsistent(const Batch& b) {
  for (int r = 0; r < b.size; ++r) {
    const float index = b.obs[static_cast<size_t>(r * b.obs_dim)];
    for (int j = 0; j < b.obs_dim; ++j) {
      const auto k = static_cast<size_t>(r * b.obs_dim + j);
      ASSERT_FLOAT_EQ(b.obs[k], index + static_cast<float>(j) / 100) << "row " << r;
      ASSERT_FLOAT_EQ(b.next_obs[k], b.obs[k] + 0.5f) << "row " << r;
    }
    const float reward = b.reward[static_cast<size_t>(r)];
    if (b.buffer[static_cast<size_t>(r)] == BUFFER_EXPERT) {
      ASSERT_FLOAT_EQ(reward, -(index + 1)) << "row " << r;
    } else {
      ASSERT_EQ(b.buffer[static_cast<size_t>(r)], BUFFER_AGENT);
      ASSERT_FLOAT_EQ(reward, index) << "row " << r;
    }
    ASSERT_FLOAT_EQ(b.action[static_cast<size_t>(r * 2)], index / 1e6f);
  }
}

}  // namespace col::replay::testing
