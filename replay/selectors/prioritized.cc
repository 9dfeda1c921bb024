#include "replay/selectors/prioritized.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace col::replay {

PrioritizedSelector::PrioritizedSelector(const PrioritizedConfig& config)
    : config_(config),
      max_priority_(config.initial_priority),
      max_leaf_(std::pow(config.initial_priority, config.alpha)) {
  COL_CHECK(config.alpha >= 0.0 && config.beta >= 0.0 && config.beta_final >= 0.0);
  COL_CHECK(config.epsilon > 0.0 && config.expert_bonus >= 0.0 && config.initial_priority > 0.0);
}

void PrioritizedSelector::SetPriority(BufferKind buffer, int64_t slot, double priority) {
  // Priorities are kept as floats; the leaf is computed from the float so that a
  // checkpoint (which stores floats) restores exactly the same tree.
  const float pf = static_cast<float>(priority);
  const double p = pf;
  SumTree& tree = buffer == BUFFER_EXPERT ? expert_tree_ : agent_tree_;
  std::vector<float>& raw = buffer == BUFFER_EXPERT ? expert_priority_ : agent_priority_;
  if (slot >= tree.size()) {
    tree.Grow(slot + 1);
    raw.resize(static_cast<size_t>(slot + 1));
  }
  raw[static_cast<size_t>(slot)] = pf;
  tree.Set(slot, p == max_priority_ ? max_leaf_ : std::pow(p, config_.alpha));
  if (p > max_priority_) {
    max_priority_ = p;
    max_leaf_ = std::pow(p, config_.alpha);
  }
}

void PrioritizedSelector::Inserted(BufferKind buffer, int64_t slot, uint64_t item_id) {
  (void)item_id;
  SetPriority(buffer, slot, max_priority_);
}

void PrioritizedSelector::UpdatePriority(BufferKind buffer, int64_t slot, float priority) {
  double p = static_cast<double>(priority) + config_.epsilon;
  if (buffer == BUFFER_EXPERT) p += config_.expert_bonus;
  SetPriority(buffer, slot, p);
}

double PrioritizedSelector::Priority(BufferKind buffer, int64_t slot) const {
  const auto& raw = buffer == BUFFER_EXPERT ? expert_priority_ : agent_priority_;
  return raw[static_cast<size_t>(slot)];
}

double PrioritizedSelector::CurrentBeta() const {
  if (config_.beta_anneal_batches == 0) return config_.beta;
  const double t = std::min(
      1.0, static_cast<double>(batches_drawn_) / static_cast<double>(config_.beta_anneal_batches));
  return config_.beta + t * (config_.beta_final - config_.beta);
}

Status PrioritizedSelector::CheckReady(int batch_size, bool expert_only,
                                       const BufferSizes& sizes) const {
  (void)batch_size;
  const int64_t pool = expert_only ? sizes.expert : sizes.expert + sizes.agent;
  if (pool == 0) {
    return FailedPrecondition(expert_only ? "prioritized: expert buffer is empty"
                                          : "prioritized: replay is empty");
  }
  return Status::Ok();
}

void PrioritizedSelector::Select(int batch_size, bool expert_only, const BufferSizes& sizes,
                                 Rng& rng, std::vector<Selection>* out) {
  const double expert_mass = expert_tree_.total();
  const double agent_mass = expert_only ? 0.0 : agent_tree_.total();
  const double total = expert_mass + agent_mass;
  const auto pool = static_cast<double>(expert_only ? sizes.expert : sizes.expert + sizes.agent);
  const double beta = CurrentBeta();
  const double segment = total / batch_size;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto n = static_cast<size_t>(batch_size);
  out->resize(n);
  // Stratified masses, split by pool: expert masses first (they are the lower
  // ones), then agent masses relative to the agent tree.
  masses_.resize(n);
  slots_.resize(n);
  size_t n_expert = 0;
  for (size_t i = 0; i < n; ++i) {
    masses_[i] = (static_cast<double>(i) + unit(rng)) * segment;
    if (masses_[i] < expert_mass || agent_mass <= 0.0) {
      masses_[i] = std::min(masses_[i], expert_mass);
      n_expert = i + 1;
    } else {
      masses_[i] -= expert_mass;
    }
  }
  if (n_expert > 0)
    expert_tree_.FindBatch(masses_.data(), static_cast<int>(n_expert), slots_.data());
  if (n_expert < n) {
    agent_tree_.FindBatch(masses_.data() + n_expert, static_cast<int>(n - n_expert),
                          slots_.data() + n_expert);
  }
  double max_weight = 0.0;
  for (size_t i = 0; i < n; ++i) {
    Selection& s = (*out)[i];
    s.buffer = i < n_expert ? BUFFER_EXPERT : BUFFER_AGENT;
    s.slot = slots_[i];
    const double leaf = (i < n_expert ? expert_tree_ : agent_tree_).Get(s.slot);
    const double p = leaf / total;
    s.probability = static_cast<float>(p);
    // Keep the unnormalised weight in masses_ (no longer needed) until the max is known.
    const double w = beta == 1.0 ? 1.0 / (pool * p) : std::pow(pool * p, -beta);
    masses_[i] = w;
    max_weight = std::max(max_weight, w);
  }
  for (size_t i = 0; i < n; ++i) (*out)[i].weight = static_cast<float>(masses_[i] / max_weight);
  ++batches_drawn_;
}

void PrioritizedSelector::SaveState(const std::vector<ItemRef>& items,
                                    PrioritySelectorState* state) const {
  state->Clear();
  state->mutable_item_id()->Reserve(static_cast<int>(items.size()));
  state->mutable_priority()->Reserve(static_cast<int>(items.size()));
  for (const ItemRef& item : items) {
    state->add_item_id(item.item_id);
    state->add_priority(static_cast<float>(Priority(item.buffer, item.slot)));
  }
  state->set_max_priority(static_cast<float>(max_priority_));
  state->set_samples_drawn(batches_drawn_);
}

void PrioritizedSelector::RestoreState(const std::vector<ItemRef>& items,
                                       const PrioritySelectorState& state) {
  if (state.max_priority() > 0.0f) {
    max_priority_ = state.max_priority();
    max_leaf_ = std::pow(max_priority_, config_.alpha);
  }
  std::unordered_map<uint64_t, float> priority;
  priority.reserve(static_cast<size_t>(state.item_id_size()));
  const int n = std::min(state.item_id_size(), state.priority_size());
  for (int i = 0; i < n; ++i) priority.emplace(state.item_id(i), state.priority(i));
  for (const ItemRef& item : items) {
    auto it = priority.find(item.item_id);
    // Items the checkpoint has no priority for keep the max priority they were inserted with.
    if (it != priority.end() && std::isfinite(it->second) && it->second > 0.0f) {
      SetPriority(item.buffer, item.slot, it->second);
    }
  }
  batches_drawn_ = state.samples_drawn();
}

}  // namespace col::replay
