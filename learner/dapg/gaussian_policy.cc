#include "learner/dapg/gaussian_policy.h"

#include <cmath>
#include <numbers>

#include "idl/base/status.h"

namespace col::learner {
namespace {

nn::MlpSpec MeanSpec(int obs_dim, int action_dim, const std::vector<int>& hidden) {
  nn::MlpSpec s;
  s.input_dim = obs_dim;
  s.hidden = hidden;
  s.output_dim = action_dim;
  s.hidden_activation = nn::Activation::kTanh;
  s.output_activation = nn::Activation::kIdentity;
  return s;
}

}  // namespace

FlatVector Flatten(const nn::MlpParams& p, const Eigen::VectorXd& tail) {
  FlatVector v(p.NumParameters() + tail.size());
  Eigen::Index at = 0;
  for (size_t k = 0; k < p.w.size(); ++k) {
    v.segment(at, p.w[k].size()) =
        Eigen::Map<const nn::Vector>(p.w[k].data(), p.w[k].size()).cast<double>();
    at += p.w[k].size();
    v.segment(at, p.b[k].size()) = p.b[k].cast<double>();
    at += p.b[k].size();
  }
  v.tail(tail.size()) = tail;
  return v;
}

GaussianPolicy::GaussianPolicy(int obs_dim, int action_dim, const std::vector<int>& hidden,
                               float init_log_std, float min_log_std)
    : mean_(MeanSpec(obs_dim, action_dim, hidden)),
      log_std_(nn::Vector::Constant(action_dim, init_log_std)),
      min_log_std_(min_log_std) {}

void GaussianPolicy::Initialize(std::mt19937_64& rng) { mean_.Initialize(rng); }

void GaussianPolicy::set_log_std(const nn::Vector& log_std) {
  COL_CHECK(log_std.size() == log_std_.size());
  log_std_ = log_std.cwiseMax(min_log_std_);
}

int64_t GaussianPolicy::NumParameters() const {
  return mean_.params().NumParameters() + log_std_.size();
}

FlatVector GaussianPolicy::Flat() const { return Flatten(mean_.params(), log_std_.cast<double>()); }

nn::MlpParams GaussianPolicy::MeanPart(const FlatVector& v) const {
  COL_CHECK(v.size() == NumParameters());
  nn::MlpParams p = nn::MlpParams::Zeros(mean_.spec());
  Eigen::Index at = 0;
  for (size_t k = 0; k < p.w.size(); ++k) {
    Eigen::Map<nn::Vector>(p.w[k].data(), p.w[k].size()) =
        v.segment(at, p.w[k].size()).cast<float>();
    at += p.w[k].size();
    p.b[k] = v.segment(at, p.b[k].size()).cast<float>();
    at += p.b[k].size();
  }
  return p;
}

void GaussianPolicy::SetFlat(const FlatVector& theta) {
  mean_.mutable_params() = MeanPart(theta);
  set_log_std(theta.tail(log_std_.size()).cast<float>());
}

nn::Matrix GaussianPolicy::Mean(const nn::Matrix& obs) const {
  nn::MlpTape tape;
  return mean_.Forward(obs, nn::Matrix(), &tape);
}

Eigen::VectorXd GaussianPolicy::LogLikelihood(const nn::Matrix& obs,
                                              const nn::Matrix& actions) const {
  const nn::Matrix mu = Mean(obs);
  COL_CHECK(actions.rows() == mu.rows() && actions.cols() == mu.cols());
  const Eigen::ArrayXd ls = log_std_.cast<double>().array();
  const double constant =
      -ls.sum() - 0.5 * static_cast<double>(ls.size()) * std::log(2.0 * std::numbers::pi);
  Eigen::VectorXd ll(mu.cols());
  for (Eigen::Index i = 0; i < mu.cols(); ++i) {
    const Eigen::ArrayXd z = (actions.col(i) - mu.col(i)).cast<double>().array() * (-ls).exp();
    ll[i] = constant - 0.5 * z.square().sum();
  }
  return ll;
}

FlatVector GaussianPolicy::LogLikelihoodGradient(const nn::Matrix& obs, const nn::Matrix& actions,
                                                 const Eigen::VectorXd& weight) const {
  nn::MlpTape tape;
  const nn::Matrix& mu = mean_.Forward(obs, nn::Matrix(), &tape);
  COL_CHECK(actions.rows() == mu.rows() && actions.cols() == mu.cols());
  COL_CHECK(weight.size() == mu.cols());
  // d log pi / d mu = (a - mu) / sigma^2; d log pi / d log_std = z^2 - 1.
  const nn::Vector inv_var = (-2.0f * log_std_.array()).exp().matrix();
  const nn::Matrix residual = actions - mu;
  nn::Matrix d_mu = residual.array().colwise() * inv_var.array();
  d_mu.array().rowwise() *= weight.cast<float>().transpose().array();
  Eigen::VectorXd d_log_std = Eigen::VectorXd::Zero(log_std_.size());
  for (Eigen::Index i = 0; i < mu.cols(); ++i) {
    const Eigen::ArrayXd z2 =
        residual.col(i).cast<double>().array().square() * inv_var.cast<double>().array();
    d_log_std += weight[i] * (z2 - 1.0).matrix();
  }
  nn::MlpParams grads = nn::MlpParams::Zeros(mean_.spec());
  mean_.Backward(&tape, d_mu, &grads, nullptr, nullptr);
  return Flatten(grads, d_log_std);
}

double MeanKl(const GaussianPolicy& old, const GaussianPolicy& next, const nn::Matrix& obs) {
  COL_CHECK(old.NumParameters() == next.NumParameters());
  const nn::Matrix mu_old = old.Mean(obs);
  const nn::Matrix mu_new = next.Mean(obs);
  const Eigen::ArrayXd lo = old.log_std().cast<double>().array();
  const Eigen::ArrayXd ln = next.log_std().cast<double>().array();
  const Eigen::ArrayXd var_old = (2.0 * lo).exp();
  const Eigen::ArrayXd inv_var_new = (-2.0 * ln).exp();
  double sum = 0.0;
  for (Eigen::Index i = 0; i < obs.cols(); ++i) {
    const Eigen::ArrayXd d = (mu_old.col(i) - mu_new.col(i)).cast<double>().array();
    sum += (ln - lo + 0.5 * (var_old + d.square()) * inv_var_new - 0.5).sum();
  }
  return obs.cols() > 0 ? sum / static_cast<double>(obs.cols()) : 0.0;
}

}  // namespace col::learner
