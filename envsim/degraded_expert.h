// An Expert wrapper that degrades another expert's actions the way ExpertQuality
// describes: "sluggish" repeats the previous action with some probability, and
// Gaussian noise is added to every component before clipping to the bounds. Its
// random stream is seeded from Reset(seed) alone, so a recording is reproducible.
// Not thread-safe: one owner.
#pragma once

#include <memory>
#include <vector>

#include "envsim/expert.h"
#include "envsim/gym_rng.h"

namespace col::envsim {

class DegradedExpert final : public Expert {
 public:
  // REQUIRES: inner != nullptr; low.size() == high.size() == the action dim;
  // quality.noise >= 0 and 0 <= quality.sluggish <= 1 (CheckExpertQuality).
  DegradedExpert(std::unique_ptr<Expert> inner, const ExpertQuality& quality,
                 std::vector<float> low, std::vector<float> high);

  void Reset(uint64_t seed) override;
  void Act(std::span<const float> obs, std::span<float> action) override;

 private:
  double Gaussian();  // standard normal (Box-Muller on NumpyRandomState doubles)

  std::unique_ptr<Expert> inner_;
  ExpertQuality quality_;
  std::vector<float> low_, high_;
  NumpyRandomState rng_;
  std::vector<float> prev_;  // the previous action of this episode (empty at the start)
};

// InvalidArgument naming the field when noise is negative or not finite, or
// sluggish is outside [0, 1].
Status CheckExpertQuality(const ExpertQuality& quality);

}  // namespace col::envsim
