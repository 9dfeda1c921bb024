// Deterministic messages the DDS tests and the peer helper both build, so the
// receiving side can check every byte it got. Pure functions.
#pragma once

#include <cstddef>
#include <cstdint>

#include "idl/proto/transitions.pb.h"
#include "idl/proto/weights.pb.h"

namespace col::dds::testing {

inline constexpr uint32_t kObsDim = 8;  // LunarLanderContinuous
inline constexpr uint32_t kActionDim = 2;
inline constexpr uint32_t kChunkSteps = 64;

// Chunk `sequence` of actor `actor_id`: 64 LunarLander steps with values derived
// from (actor_id, sequence).
inline TransitionChunk MakeChunk(uint32_t actor_id, uint64_t sequence) {
  TransitionChunk c;
  c.set_actor_id(actor_id);
  auto* env = c.mutable_env();
  env->set_name("lunar-lander-continuous");
  env->set_obs_dim(kObsDim);
  env->set_action_dim(kActionDim);
  env->add_action_low(-1.0f);
  env->add_action_low(-1.0f);
  env->add_action_high(1.0f);
  env->add_action_high(1.0f);
  env->set_max_episode_steps(1000);
  c.set_episode_id(sequence / 16);
  c.set_first_step(static_cast<uint32_t>((sequence % 16) * kChunkSteps));
  c.set_policy_version(sequence / 100);
  c.set_num_steps(kChunkSteps);
  c.set_sequence(sequence);
  const float base = static_cast<float>(actor_id) * 1000.0f + static_cast<float>(sequence % 997);
  for (uint32_t s = 0; s < kChunkSteps; ++s) {
    for (uint32_t i = 0; i < kObsDim; ++i) {
      c.add_obs(base + 0.01f * static_cast<float>(s * kObsDim + i));
      c.add_next_obs(base + 0.01f * static_cast<float>((s + 1) * kObsDim + i));
    }
    for (uint32_t i = 0; i < kActionDim; ++i) c.add_action(0.001f * static_cast<float>(s + i));
    c.add_reward(-0.5f + 0.01f * static_cast<float>(s));
    c.add_terminal(s == kChunkSteps - 1 && sequence % 16 == 15);
    c.add_truncated(false);
  }
  return c;
}

// A snapshot of about `bytes` of float data in one tensor, tagged `version`.
inline WeightSnapshot MakeWeights(size_t bytes, uint64_t version) {
  WeightSnapshot w;
  w.set_version(version);
  w.set_learner_step(version * 1000);
  w.set_architecture("mlp 8-128-128-128-2 elu tanh");
  w.set_obs_dim(kObsDim);
  w.set_action_dim(kActionDim);
  w.set_phase("train");
  auto* t = w.add_tensors();
  t->set_name("actor/0/w");
  const size_t n = bytes / sizeof(float);
  t->add_shape(static_cast<uint32_t>(n));
  t->mutable_data()->Reserve(static_cast<int>(n));
  for (size_t i = 0; i < n; ++i)
    t->add_data(static_cast<float>((i * 2654435761u) % 10007) * 1e-3f + version);
  return w;
}

}  // namespace col::dds::testing
