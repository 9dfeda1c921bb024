#include "actors/noise_factory.h"

#include <cmath>

#include "actors/noise/gaussian.h"
#include "actors/noise/ornstein_uhlenbeck.h"

namespace col::actors {

Status ValidateNoiseConfig(const NoiseConfig& c) {
  if (c.kind != "gaussian" && c.kind != "ou" && c.kind != "none" && c.kind != "policy") {
    return InvalidArgument("noise: '" + c.kind + "' is not one of gaussian, ou, none, policy");
  }
  if (!std::isfinite(c.sigma) || c.sigma < 0) return InvalidArgument("noise_sigma: must be >= 0");
  if (c.kind == "ou" && !(c.ou_theta > 0 && c.ou_theta * OrnsteinUhlenbeckConfig{}.dt <= 1)) {
    return InvalidArgument("ou_theta: must be in (0, 1/dt]");
  }
  return Status::Ok();
}

std::unique_ptr<ActionNoise> MakeNoise(const NoiseConfig& c, int action_dim, uint64_t seed) {
  if (c.kind == "gaussian") {
    return std::make_unique<GaussianNoise>(GaussianNoiseConfig{.sigma = c.sigma, .seed = seed});
  }
  if (c.kind == "policy") {
    return std::make_unique<GaussianNoise>(GaussianNoiseConfig{.sigma = 1.0f, .seed = seed});
  }
  if (c.kind == "ou") {
    OrnsteinUhlenbeckConfig oc;
    oc.theta = c.ou_theta;
    oc.sigma = c.sigma;
    oc.seed = seed;
    return std::make_unique<OrnsteinUhlenbeckNoise>(oc, action_dim);
  }
  return nullptr;
}

}  // namespace col::actors
