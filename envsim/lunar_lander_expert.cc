#include "envsim/lunar_lander_expert.h"

#include <algorithm>
#include <cmath>

#include "idl/base/status.h"

namespace col::envsim {
namespace {

class LunarLanderExpert final : public Expert {
 public:
  void Reset(uint64_t /*seed*/) override {}
  void Act(std::span<const float> obs, std::span<float> action) override {
    LunarLanderHeuristic(obs, action);
  }
};

}  // namespace

void LunarLanderHeuristic(std::span<const float> obs, std::span<float> action) {
  COL_CHECK(obs.size() == 8 && action.size() == 2);
  // numpy 1.x: float32 scalars times Python floats are float64 (SPEC.md §7).
  const double s0 = obs[0], s1 = obs[1], s2 = obs[2], s3 = obs[3], s4 = obs[4], s5 = obs[5];
  double angle_targ = s0 * 0.5 + s2 * 1.0;
  angle_targ = std::clamp(angle_targ, -0.4, 0.4);
  const double hover_targ = 0.55 * std::fabs(s0);
  double angle_todo = (angle_targ - s4) * 0.5 - s5 * 1.0;
  double hover_todo = (hover_targ - s1) * 0.5 - s3 * 0.5;
  if (obs[6] != 0.0f || obs[7] != 0.0f) {
    angle_todo = 0;
    hover_todo = -s3 * 0.5;
  }
  action[0] = static_cast<float>(std::clamp(hover_todo * 20 - 1, -1.0, 1.0));
  action[1] = static_cast<float>(std::clamp(-angle_todo * 20, -1.0, 1.0));
}

std::unique_ptr<Expert> MakeLunarLanderExpert() { return std::make_unique<LunarLanderExpert>(); }

}  // namespace col::envsim
