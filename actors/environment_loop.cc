#include "actors/environment_loop.h"

#include <algorithm>
#include <chrono>

#include "idl/base/clock.h"

namespace col::actors {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

void Clip(std::span<float> a, const EnvironmentSpec& spec) {
  for (size_t i = 0; i < a.size(); ++i)
    a[i] = std::clamp(a[i], spec.action_low[i], spec.action_high[i]);
}

}  // namespace

uint64_t EpisodeSeed(uint64_t base_seed, uint32_t actor_id, uint64_t episode_index) {
  const uint64_t h = SplitMix64(SplitMix64(base_seed) ^ SplitMix64(actor_id + 0x1234567ULL) ^
                                SplitMix64(episode_index * 0x9e3779b97f4a7c15ULL + 17));
  return h & 0x7fffffffULL;
}

EnvironmentLoop::EnvironmentLoop(std::vector<std::unique_ptr<envsim::Environment>> envs,
                                 Actor* actor, LoopConfig config, EpisodeObserver on_episode)
    : envs_(std::move(envs)),
      actor_(actor),
      config_(config),
      on_episode_(std::move(on_episode)),
      slots_(envs_.size()),
      policy_noise_(config_.noise.kind == "policy") {
  COL_CHECK(!envs_.empty());
  COL_CHECK(actor_ != nullptr);
  COL_CHECK(ValidateNoiseConfig(config_.noise).ok());
  const auto& spec = envs_.front()->spec();
  for (auto& s : slots_) {
    s.obs.resize(static_cast<size_t>(spec.obs_dim));
    s.next_obs.resize(static_cast<size_t>(spec.obs_dim));
    s.action.resize(static_cast<size_t>(spec.action_dim));
    s.noise_sample.resize(static_cast<size_t>(spec.action_dim));
  }
}

EnvironmentLoop::~EnvironmentLoop() = default;

void EnvironmentLoop::StartEpisode(size_t i) {
  Slot& s = slots_[i];
  s.episode_id = episodes_++;
  s.seed = EpisodeSeed(config_.seed, config_.actor_id, s.episode_id);
  s.length = 0;
  s.episode_return = 0.0;
  s.discounted_return = 0.0;
  s.discount_power = 1.0;
  s.interventions = 0;
  s.intervention_steps = 0;
  s.last_by_pilot = false;
  envs_[i]->Reset(s.seed, s.obs);
  s.noise = MakeNoise(config_.noise, spec().action_dim, SplitMix64(s.seed ^ 0x5bd1e995ULL));
  s.running = true;
}

void EnvironmentLoop::AddReward(Slot& s, double reward) const {
  ++s.length;
  s.episode_return += reward;
  s.discounted_return += s.discount_power * reward;
  s.discount_power *= config_.discount;
}

EpisodeSummary EnvironmentLoop::Summary(const Slot& s, EndReason end, bool evaluation) const {
  EpisodeSummary e;
  e.set_actor_id(config_.actor_id);
  e.set_episode_id(s.episode_id);
  e.set_episode_return(s.episode_return);
  e.set_length(s.length);
  e.set_end(end);
  e.set_policy_version(actor_->policy_version());
  e.set_evaluation(evaluation);
  e.set_seed(s.seed);
  e.set_env_name(spec().name);
  e.set_actor_env_steps(env_steps_);
  e.set_wall_time(UnixSeconds());
  e.set_learner_step(actor_->learner_step());
  if (config_.discount > 0.0) e.set_discounted_return(s.discounted_return);
  e.set_interventions(s.interventions);
  e.set_intervention_steps(s.intervention_steps);
  return e;
}

bool EnvironmentLoop::between_episodes() const {
  return std::none_of(slots_.begin(), slots_.end(), [](const Slot& s) { return s.running; });
}

Status EnvironmentLoop::StepAll() {
  Status first_error;
  for (size_t i = 0; i < envs_.size(); ++i) {
    Slot& s = slots_[i];
    if (!s.running) StartEpisode(i);
    const bool by_pilot = i == 0 && cockpit_ != nullptr && cockpit_->PilotAction(s.obs, s.action);
    if (!by_pilot) {
      actor_->SelectAction(s.obs, s.action);
      if (s.noise != nullptr && policy_noise_) {
        // The Gaussian policy's own sample, kept unclipped so the learner's
        // log-likelihood is of the action drawn (the environment clips it).
        s.noise->Sample(s.noise_sample);
        const std::span<const float> std = actor_->action_std();
        for (size_t k = 0; k < s.action.size() && k < std.size(); ++k) {
          s.action[k] += std[k] * s.noise_sample[k];
        }
      } else if (s.noise != nullptr) {
        s.noise->Sample(s.noise_sample);
        for (size_t k = 0; k < s.action.size(); ++k) s.action[k] += s.noise_sample[k];
        Clip(s.action, spec());
      }
    }
    const envsim::StepResult r = envs_[i]->Step(s.action, s.next_obs);
    ++env_steps_;
    AddReward(s, r.reward);
    Step step{
        s.obs, s.action, r.reward, s.next_obs, r.terminated, r.truncated, actor_->policy_version()};
    Status st;
    if (by_pilot) {
      if (!s.last_by_pilot) {
        ++s.interventions;
        ++interventions_;
      }
      ++s.intervention_steps;
      ++intervention_steps_;
      st = actor_->ObserveIntervention(static_cast<int>(i), s.episode_id, step, cockpit_->pilot());
    } else {
      if (s.last_by_pilot) st = actor_->FlushInterventions();
      if (st.ok()) st = actor_->Observe(static_cast<int>(i), s.episode_id, step);
    }
    s.last_by_pilot = by_pilot;
    if (!st.ok() && first_error.ok()) first_error = st;
    if (i == 0 && cockpit_ != nullptr) {
      cockpit_->Stepped({.episode_id = s.episode_id,
                         .seed = s.seed,
                         .index = s.length - 1,
                         .episode_return = s.episode_return,
                         .by_pilot = by_pilot,
                         .step = &step});
    }
    std::swap(s.obs, s.next_obs);
    if (r.terminated || r.truncated) {
      s.running = false;
      if (on_episode_) on_episode_(Summary(s, r.end, /*evaluation=*/false));
    }
  }
  return first_error;
}

std::vector<EpisodeSummary> EnvironmentLoop::Evaluate(std::span<const uint64_t> seeds) {
  std::vector<EpisodeSummary> out;
  envsim::Environment& env = *envs_.front();
  Slot& s = slots_.front();
  if (s.running) (void)actor_->Flush();
  s.running = false;
  Slot e;
  e.obs.resize(s.obs.size());
  e.next_obs.resize(s.next_obs.size());
  e.action.resize(s.action.size());
  for (uint64_t seed : seeds) {
    e.seed = seed;
    e.episode_id = seed;
    e.length = 0;
    e.episode_return = 0.0;
    e.discounted_return = 0.0;
    e.discount_power = 1.0;
    env.Reset(seed, e.obs);
    const std::vector<float> initial_obs = e.obs;
    for (;;) {
      actor_->SelectAction(e.obs, e.action);
      const envsim::StepResult r = env.Step(e.action, e.next_obs);
      AddReward(e, r.reward);
      std::swap(e.obs, e.next_obs);
      if (r.terminated || r.truncated) {
        out.push_back(Summary(e, r.end, /*evaluation=*/true));
        out.back().mutable_initial_obs()->Assign(initial_obs.begin(), initial_obs.end());
        if (on_episode_) on_episode_(out.back());
        break;
      }
    }
  }
  return out;
}

Status EnvironmentLoop::AbortEpisodes() {
  for (auto& s : slots_) s.running = false;
  return actor_->Flush();
}

}  // namespace col::actors
