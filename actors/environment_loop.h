// EnvironmentLoop (Acme's name) steps K environments with one policy plus
// exploration noise, feeds every step to an adder and reports every finished
// episode. The same loop serves col-train (in-process replay sink) and
// col-actor (DDS sink), and evaluation (no noise, no adder, fixed seeds). With a
// Cockpit (col-actor), a pilot may drive env slot 0: its steps take the pilot's
// action without noise and go to the actor's intervention adder.
// Not thread-safe: one owner.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "actors/actor.h"
#include "actors/adder.h"
#include "actors/cockpit.h"
#include "actors/noise_factory.h"
#include "envsim/environment.h"
#include "idl/proto/transitions.pb.h"

namespace col::actors {

struct LoopConfig {
  uint32_t actor_id = 0;  // tags transitions and episode summaries
  uint64_t seed = 0;      // base of this actor's episode seed stream
  // Exploration noise of training episodes, seeded per episode from its seed
  // (kind "none": the deterministic policy; "policy": the actor's Gaussian
  // policy, std from its weights, actions left unclipped). Evaluate never adds
  // noise (a Gaussian policy evaluates its mean).
  NoiseConfig noise{.kind = "none"};
  // Discount of EpisodeSummary.discounted_return (the learner's gamma; 0: the
  // summaries have none).
  double discount = 0.0;
};

// Deterministic, well-spread episode seed for (base seed, actor, episode index),
// below 2^31 so every environment's seeding accepts it.
uint64_t EpisodeSeed(uint64_t base_seed, uint32_t actor_id, uint64_t episode_index);

class EnvironmentLoop {
 public:
  using EpisodeObserver = std::function<void(const EpisodeSummary&)>;

  // `envs` must be non-empty and share one spec; `config.noise` must be valid.
  // `actor` outlives the loop (several loops may share one, e.g. training and
  // evaluation in col-train).
  EnvironmentLoop(std::vector<std::unique_ptr<envsim::Environment>> envs, Actor* actor,
                  LoopConfig config, EpisodeObserver on_episode);
  ~EnvironmentLoop();
  EnvironmentLoop(const EnvironmentLoop&) = delete;
  EnvironmentLoop& operator=(const EnvironmentLoop&) = delete;

  // Steps every environment once, resetting those that have no running episode,
  // and has the actor observe each step. Returns the actor's (adder's) error (the
  // step itself has happened).
  Status StepAll();

  // Runs one complete episode per seed on the first environment with the
  // deterministic policy (no noise, nothing observed): evaluation. Aborts any
  // episode that environment had running.
  std::vector<EpisodeSummary> Evaluate(std::span<const uint64_t> seeds);

  // Ends every running episode without an end step (partial chunks are flushed).
  Status AbortEpisodes();

  // Lets `cockpit` (outliving the loop; null: none) drive slot 0 and see its steps.
  void set_cockpit(Cockpit* cockpit) { cockpit_ = cockpit; }

  // No episode is running: the next StepAll starts new ones. An on-policy actor
  // (DAPG) takes new weights only then, so each episode is one policy's.
  bool between_episodes() const;

  const EnvironmentSpec& spec() const { return envs_.front()->spec(); }
  uint64_t env_steps() const { return env_steps_; }
  // Human interventions since start: maximal runs of pilot-driven steps in one
  // episode (the running episode's included), and the steps in them.
  uint64_t interventions() const { return interventions_; }
  uint64_t intervention_steps() const { return intervention_steps_; }
  uint64_t episodes() const { return episodes_; }
  // Continues counting from a checkpoint: the next episode gets index `episodes`,
  // so episode seeds continue the same stream.
  void SetCounters(uint64_t env_steps, uint64_t episodes) {
    env_steps_ = env_steps;
    episodes_ = episodes;
  }

 private:
  struct Slot {
    bool running = false;
    uint64_t episode_id = 0;
    uint64_t seed = 0;
    uint32_t length = 0;
    double episode_return = 0.0;
    double discounted_return = 0.0;   // sum of discount^t r_t so far
    double discount_power = 1.0;      // discount^length
    uint32_t interventions = 0;       // runs of pilot steps in this episode
    uint32_t intervention_steps = 0;  // pilot steps in this episode
    bool last_by_pilot = false;       // the previous step of this episode was a pilot's
    std::vector<float> obs, next_obs, action, noise_sample;
    std::unique_ptr<ActionNoise> noise;  // this episode's noise (null: none)
  };
  void StartEpisode(size_t i);
  // Adds a step's reward to the slot's returns and length.
  void AddReward(Slot& s, double reward) const;
  EpisodeSummary Summary(const Slot& s, EndReason end, bool evaluation) const;

  std::vector<std::unique_ptr<envsim::Environment>> envs_;
  Actor* actor_;
  const LoopConfig config_;
  EpisodeObserver on_episode_;
  std::vector<Slot> slots_;
  Cockpit* cockpit_ = nullptr;
  uint64_t interventions_ = 0;
  uint64_t intervention_steps_ = 0;
  uint64_t env_steps_ = 0;
  uint64_t episodes_ = 0;    // started episodes (the next episode id)
  const bool policy_noise_;  // noise kind "policy"
};

}  // namespace col::actors
