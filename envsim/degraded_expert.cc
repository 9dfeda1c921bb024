#include "envsim/degraded_expert.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace col::envsim {
namespace {

// The noise stream's key: the seed's two words plus a tag, so it never coincides
// with an environment stream seeded from the same number.
NumpyRandomState NoiseStream(uint64_t seed) {
  const uint32_t key[3] = {static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                           0x6e6f6973u /* "nois" */};
  return NumpyRandomState::FromKey(key);
}

}  // namespace

Status CheckExpertQuality(const ExpertQuality& q) {
  if (!std::isfinite(q.noise) || q.noise < 0.0f) {
    return InvalidArgument("expert quality: noise " + std::to_string(q.noise) +
                           " must be a finite value >= 0");
  }
  if (!(q.sluggish >= 0.0f && q.sluggish <= 1.0f)) {
    return InvalidArgument("expert quality: sluggish " + std::to_string(q.sluggish) +
                           " must be a probability in [0, 1]");
  }
  return Status::Ok();
}

DegradedExpert::DegradedExpert(std::unique_ptr<Expert> inner, const ExpertQuality& quality,
                               std::vector<float> low, std::vector<float> high)
    : inner_(std::move(inner)),
      quality_(quality),
      low_(std::move(low)),
      high_(std::move(high)),
      rng_(NoiseStream(0)) {
  COL_CHECK(inner_ != nullptr);
  COL_CHECK(low_.size() == high_.size() && !low_.empty());
  COL_CHECK(CheckExpertQuality(quality_).ok());
}

void DegradedExpert::Reset(uint64_t seed) {
  inner_->Reset(seed);
  rng_ = NoiseStream(seed);
  prev_.clear();
}

double DegradedExpert::Gaussian() {
  // 1 - U lies in (0, 1], so the log is finite.
  const double u1 = 1.0 - rng_.NextDouble(), u2 = rng_.NextDouble();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

void DegradedExpert::Act(std::span<const float> obs, std::span<float> action) {
  COL_CHECK(action.size() == low_.size());
  // One draw per step for the sluggish decision whenever sluggish > 0, so the
  // stream does not depend on whether the previous action existed.
  const bool repeat = quality_.sluggish > 0.0f && rng_.NextDouble() < quality_.sluggish;
  if (repeat && !prev_.empty()) {
    std::copy(prev_.begin(), prev_.end(), action.begin());
    return;
  }
  inner_->Act(obs, action);
  for (size_t i = 0; i < action.size(); ++i) {
    float a = action[i];
    if (quality_.noise > 0.0f) a += static_cast<float>(quality_.noise * Gaussian());
    action[i] = std::clamp(a, low_[i], high_[i]);
  }
  prev_.assign(action.begin(), action.end());
}

}  // namespace col::envsim
