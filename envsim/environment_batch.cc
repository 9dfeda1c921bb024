#include "envsim/environment_batch.h"

#include <algorithm>

namespace col::envsim {

Result<std::unique_ptr<EnvironmentBatch>> EnvironmentBatch::Make(
    const std::string& env_name, const EnvironmentBatchConfig& config) {
  if (config.num_envs < 1 || config.num_envs > 4096) {
    return InvalidArgument("environment batch: num_envs " + std::to_string(config.num_envs) +
                           " is outside 1..4096");
  }
  std::vector<std::unique_ptr<Environment>> envs;
  for (int i = 0; i < config.num_envs; ++i) {
    COL_ASSIGN_OR_RETURN(auto env, MakeEnvironment(env_name));
    envs.push_back(std::move(env));
  }
  return std::make_unique<EnvironmentBatch>(std::move(envs), config.first_seed);
}

EnvironmentBatch::EnvironmentBatch(std::vector<std::unique_ptr<Environment>> envs,
                                   uint64_t first_seed)
    : envs_(std::move(envs)), next_seed_(first_seed) {
  COL_CHECK(!envs_.empty());
  spec_ = envs_[0]->spec();
  for (const auto& e : envs_) {
    COL_CHECK(e->spec().name == spec_.name && e->spec().obs_dim == spec_.obs_dim &&
              e->spec().action_dim == spec_.action_dim);
  }
  const size_t k = envs_.size();
  obs_.resize(k * spec_.obs_dim);
  next_obs_.resize(k * spec_.obs_dim);
  infos_.resize(k);
  seeds_.resize(k);
  lengths_.resize(k);
  returns_.resize(k);
  for (int i = 0; i < size(); ++i) StartEpisode(i);
}

std::span<const float> EnvironmentBatch::obs(int i) const {
  COL_CHECK(i >= 0 && i < size());
  return std::span<const float>(obs_).subspan(static_cast<size_t>(i) * spec_.obs_dim,
                                              spec_.obs_dim);
}

std::span<const float> EnvironmentBatch::next_obs(int i) const {
  COL_CHECK(i >= 0 && i < size());
  return std::span<const float>(next_obs_).subspan(static_cast<size_t>(i) * spec_.obs_dim,
                                                   spec_.obs_dim);
}

void EnvironmentBatch::StartEpisode(int i) {
  seeds_[i] = next_seed_++;
  lengths_[i] = 0;
  returns_[i] = 0.0;
  std::span<float> row(obs_.data() + static_cast<size_t>(i) * spec_.obs_dim, spec_.obs_dim);
  envs_[i]->Reset(seeds_[i], row);
}

void EnvironmentBatch::Step(std::span<const float> actions) {
  const size_t od = spec_.obs_dim, ad = spec_.action_dim;
  COL_CHECK(actions.size() == envs_.size() * ad);
  for (size_t i = 0; i < envs_.size(); ++i) {
    std::span<float> next(next_obs_.data() + i * od, od);
    BatchStepInfo& info = infos_[i];
    info.step = envs_[i]->Step(actions.subspan(i * ad, ad), next);
    info.episode_seed = seeds_[i];
    info.episode_length = ++lengths_[i];
    info.episode_return = (returns_[i] += info.step.reward);
    info.reset = info.step.terminated || info.step.truncated;
    if (info.reset) {
      StartEpisode(static_cast<int>(i));
    } else {
      std::copy(next.begin(), next.end(), obs_.begin() + i * od);
    }
  }
}

}  // namespace col::envsim
