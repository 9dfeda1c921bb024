#include "learner/dapg/value_baseline.h"

#include <algorithm>
#include <numeric>

namespace col::learner {
namespace {

nn::MlpSpec BaselineSpec(int obs_dim, const std::vector<int>& hidden) {
  nn::MlpSpec s;
  s.input_dim = obs_dim + 4;
  s.hidden = hidden;
  s.output_dim = 1;
  s.hidden_activation = nn::Activation::kRelu;
  s.output_activation = nn::Activation::kIdentity;
  return s;
}

}  // namespace

ValueBaseline::ValueBaseline(int obs_dim, const ValueBaselineConfig& config)
    : config_(config),
      net_(BaselineSpec(obs_dim, config.hidden)),
      adam_(nn::AdamConfig{.learning_rate = config.learning_rate}, net_.spec()) {}

void ValueBaseline::Initialize(std::mt19937_64& rng) { net_.Initialize(rng); }

nn::Matrix ValueBaseline::Features(const nn::Matrix& obs, const std::vector<Episode>& episodes) {
  const Eigen::Index d = obs.rows();
  nn::Matrix f(d + 4, obs.cols());
  f.topRows(d) = obs.cwiseMax(-10.0f).cwiseMin(10.0f) / 10.0f;
  for (const Episode& e : episodes) {
    for (int i = e.begin; i < e.end; ++i) {
      const double t = static_cast<double>(i - e.begin) / 1000.0;
      double power = t;
      for (int j = 0; j < 4; ++j, power *= t) f(d + j, i) = static_cast<float>(power);
    }
  }
  return f;
}

Eigen::VectorXd ValueBaseline::Predict(const nn::Matrix& features) const {
  nn::MlpTape tape;
  return net_.Forward(features, nn::Matrix(), &tape).row(0).transpose().cast<double>();
}

double ValueBaseline::Fit(const nn::Matrix& features, const Eigen::VectorXd& returns,
                          std::mt19937_64& rng) {
  const auto n = static_cast<int>(features.cols());
  COL_CHECK(returns.size() == n);
  const double mse_before = n > 0 ? (Predict(features) - returns).squaredNorm() / n : 0.0;
  std::vector<int> order(static_cast<size_t>(n));
  nn::Matrix x(features.rows(), config_.batch_size);
  nn::Matrix y(1, config_.batch_size);
  nn::MlpTape tape;
  nn::MlpParams grads = nn::MlpParams::Zeros(net_.spec());
  const int batches = n / config_.batch_size;
  for (int epoch = 0; epoch < config_.epochs && batches > 0; ++epoch) {
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    for (int b = 0; b < batches; ++b) {
      for (int j = 0; j < config_.batch_size; ++j) {
        const int row = order[static_cast<size_t>(b * config_.batch_size + j)];
        x.col(j) = features.col(row);
        y(0, j) = static_cast<float>(returns[row]);
      }
      const nn::Matrix& v = net_.Forward(x, nn::Matrix(), &tape);
      // d/dV of mean (V - y)^2.
      const nn::Matrix d_out = (v - y) * (2.0f / static_cast<float>(config_.batch_size));
      net_.Backward(&tape, d_out, &grads, nullptr, nullptr);
      adam_.Step(grads, &net_);
    }
  }
  return mse_before;
}

}  // namespace col::learner
