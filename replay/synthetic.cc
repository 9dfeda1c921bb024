#include "replay/synthetic.h"

#include <random>

namespace col::replay {

EnvSpec LanderSpec() {
  EnvSpec s;
  s.set_name("lunar-lander-continuous");
  s.set_obs_dim(8);
  s.set_action_dim(2);
  for (int i = 0; i < 2; ++i) {
    s.add_action_low(-1.0f);
    s.add_action_high(1.0f);
  }
  s.set_max_episode_steps(1000);
  return s;
}

namespace {

template <typename Msg>
void Fill(const EnvSpec& env, uint32_t steps, uint64_t seed, bool terminal_last, Msg* m) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  m->set_num_steps(steps);
  const uint32_t od = env.obs_dim(), ad = env.action_dim();
  for (uint32_t i = 0; i < steps * od; ++i) m->add_obs(u(rng));
  for (uint32_t i = 0; i < steps * ad; ++i) m->add_action(u(rng));
  for (uint32_t i = 0; i < steps; ++i) m->add_reward(u(rng));
  for (uint32_t i = 0; i < steps * od; ++i) m->add_next_obs(u(rng));
  for (uint32_t i = 0; i < steps; ++i) {
    m->add_terminal(terminal_last && i + 1 == steps);
    m->add_truncated(false);
  }
}

}  // namespace

TransitionChunk SyntheticChunk(const EnvSpec& env, uint32_t steps, uint64_t seed, uint32_t actor_id,
                               uint64_t sequence, bool terminal_last) {
  TransitionChunk c;
  c.set_actor_id(actor_id);
  *c.mutable_env() = env;
  c.set_episode_id(seed);
  c.set_sequence(sequence);
  c.set_policy_version(sequence);
  Fill(env, steps, seed, terminal_last, &c);
  return c;
}

DemoEpisode SyntheticEpisode(const EnvSpec& env, uint32_t steps, uint64_t seed) {
  DemoEpisode e;
  e.set_seed(seed);
  Fill(env, steps, seed, true, &e);
  e.set_end(END_LANDED);
  return e;
}

}  // namespace col::replay
