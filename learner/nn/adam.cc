#include "learner/nn/adam.h"

#include <cmath>

#include "idl/base/status.h"

namespace col::learner::nn {
namespace {

template <typename Param>
void StepOne(const Param& g, float b1, float b2, float step, float bc2_sqrt_inv, float eps,
             Param* m, Param* v, Param* theta) {
  m->array() = b1 * m->array() + (1.0f - b1) * g.array();
  v->array() = b2 * v->array() + (1.0f - b2) * g.array().square();
  theta->array() -= step * m->array() / (v->array().sqrt() * bc2_sqrt_inv + eps);
}

}  // namespace

Adam::Adam(AdamConfig config, const MlpSpec& spec)
    : config_(config), m_(MlpParams::Zeros(spec)), v_(MlpParams::Zeros(spec)) {}

void Adam::Step(const MlpParams& grads, Mlp* net) {
  MlpParams& p = net->mutable_params();
  COL_CHECK(grads.w.size() == p.w.size() && m_.w.size() == p.w.size());
  ++t_;
  const double t = static_cast<double>(t_);
  const double bc1 = 1.0 - std::pow(static_cast<double>(config_.beta1), t);
  const double bc2 = 1.0 - std::pow(static_cast<double>(config_.beta2), t);
  const auto step = static_cast<float>(config_.learning_rate / bc1);
  const auto bc2_sqrt_inv = static_cast<float>(1.0 / std::sqrt(bc2));
  for (size_t k = 0; k < p.w.size(); ++k) {
    StepOne(grads.w[k], config_.beta1, config_.beta2, step, bc2_sqrt_inv, config_.epsilon, &m_.w[k],
            &v_.w[k], &p.w[k]);
    StepOne(grads.b[k], config_.beta1, config_.beta2, step, bc2_sqrt_inv, config_.epsilon, &m_.b[k],
            &v_.b[k], &p.b[k]);
  }
}

void Adam::Restore(uint64_t t, MlpParams m, MlpParams v) {
  t_ = t;
  m_ = std::move(m);
  v_ = std::move(v);
}

}  // namespace col::learner::nn
