#include "learner/nn/mlp.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "idl/base/status.h"

namespace col::learner::nn {
namespace {

// Applies `activation` in place to a matrix or vector expression.
template <typename Derived>
void Activate(Activation activation, Eigen::MatrixBase<Derived>& z) {
  auto a = z.array();
  switch (activation) {
    case Activation::kIdentity:
      return;
    case Activation::kRelu:
      a = a.max(0.0f);
      return;
    case Activation::kElu:  // max(z, 0) + exp(min(z, 0)) - 1: vectorised, no overflow
      a = a.max(0.0f) + (a.min(0.0f).exp() - 1.0f);
      return;
    case Activation::kTanh:
      a = a.tanh();
      return;
  }
}

// delta *= f'(z), written in terms of the activation's output y = f(z).
void MultiplyByDerivative(Activation activation, const Matrix& y, Matrix* delta) {
  auto d = delta->array();
  auto o = y.array();
  switch (activation) {
    case Activation::kIdentity:
      return;
    case Activation::kRelu:
      d = (o > 0.0f).select(d, 0.0f);
      return;
    case Activation::kElu:  // f'(z) = 1 for z > 0, else exp(z) = y + 1
      d = (o > 0.0f).select(d, d * (o + 1.0f));
      return;
    case Activation::kTanh:
      d = d * (1.0f - o.square());
      return;
  }
}

}  // namespace

int MlpSpec::OutputWidth(int k) const {
  return k == num_layers() - 1 ? output_dim : hidden[static_cast<size_t>(k)];
}

int MlpSpec::MainInputWidth(int k) const {
  return k == 0 ? input_dim : hidden[static_cast<size_t>(k - 1)];
}

int MlpSpec::InputWidth(int k) const {
  return MainInputWidth(k) + (side_input_dim > 0 && k == side_input_layer ? side_input_dim : 0);
}

Activation MlpSpec::LayerActivation(int k) const {
  return k == num_layers() - 1 ? output_activation : hidden_activation;
}

// Formatted with fmt, not std::string's operator+: GCC 12 at -O3 raises a false -Wrestrict on
// "literal" + std::string (GCC PR105651), which fails the portable build's -Werror.
std::string MlpSpec::Architecture() const {
  fmt::memory_buffer s;
  fmt::format_to(std::back_inserter(s), "mlp {}", input_dim);
  for (int h : hidden) fmt::format_to(std::back_inserter(s), "-{}", h);
  fmt::format_to(std::back_inserter(s), "-{} {} {}", output_dim, ActivationName(hidden_activation),
                 ActivationName(output_activation));
  if (side_input_dim > 0) {
    fmt::format_to(std::back_inserter(s), " side {}@{}", side_input_dim, side_input_layer);
  }
  return fmt::to_string(s);
}

MlpParams MlpParams::Zeros(const MlpSpec& spec) {
  MlpParams p;
  for (int k = 0; k < spec.num_layers(); ++k) {
    p.w.push_back(Matrix::Zero(spec.OutputWidth(k), spec.InputWidth(k)));
    p.b.push_back(Vector::Zero(spec.OutputWidth(k)));
  }
  return p;
}

void MlpParams::SetZero() {
  for (auto& m : w) m.setZero();
  for (auto& v : b) v.setZero();
}

int64_t MlpParams::NumParameters() const {
  int64_t n = 0;
  for (const auto& m : w) n += m.size();
  for (const auto& v : b) n += v.size();
  return n;
}

Mlp::Mlp(MlpSpec spec) : spec_(std::move(spec)) {
  COL_CHECK(spec_.input_dim > 0 && spec_.output_dim > 0);
  for (int h : spec_.hidden) COL_CHECK(h > 0);
  COL_CHECK(spec_.side_input_dim == 0 ||
            (spec_.side_input_layer >= 0 && spec_.side_input_layer < spec_.num_layers()));
  params_ = MlpParams::Zeros(spec_);
}

void Mlp::Initialize(std::mt19937_64& rng) {
  for (int k = 0; k < spec_.num_layers(); ++k) {
    const bool output = k == spec_.num_layers() - 1;
    const float bound = output ? 3e-3f : 1.0f / std::sqrt(static_cast<float>(spec_.InputWidth(k)));
    std::uniform_real_distribution<float> u(-bound, bound);
    Matrix& w = params_.w[static_cast<size_t>(k)];
    for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = u(rng);
    for (auto& x : params_.b[static_cast<size_t>(k)]) x = u(rng);
  }
}

const Matrix& Mlp::Forward(ConstMatrixRef x, ConstMatrixRef side, MlpTape* tape) const {
  const int layers = spec_.num_layers();
  COL_CHECK(x.rows() == spec_.input_dim);
  COL_CHECK(spec_.side_input_dim == 0 ||
            (side.rows() == spec_.side_input_dim && side.cols() == x.cols()));
  tape->input = x;
  if (spec_.side_input_dim > 0) tape->side = side;
  tape->out.resize(static_cast<size_t>(layers));
  for (int k = 0; k < layers; ++k) {
    const auto& w = params_.w[static_cast<size_t>(k)];
    const Matrix& in = k == 0 ? tape->input : tape->out[static_cast<size_t>(k - 1)];
    Matrix& z = tape->out[static_cast<size_t>(k)];
    const int main = spec_.MainInputWidth(k);
    // Bias first, then accumulate the products: saves the product's zero-fill pass.
    z.resize(w.rows(), x.cols());
    const Vector& bias = params_.b[static_cast<size_t>(k)];
    for (Eigen::Index j = 0; j < x.cols(); ++j) z.col(j) = bias;
    z.noalias() += w.leftCols(main) * in;
    if (spec_.side_input_dim > 0 && k == spec_.side_input_layer) {
      z.noalias() += w.rightCols(spec_.side_input_dim) * tape->side;
    }
    Activate(spec_.LayerActivation(k), z);
  }
  return tape->out.back();
}

void Mlp::Backward(MlpTape* tape, ConstMatrixRef d_out, MlpParams* grads, Matrix* d_side,
                   Matrix* d_input) const {
  const int layers = spec_.num_layers();
  COL_CHECK(static_cast<int>(tape->out.size()) == layers);
  COL_CHECK(d_out.rows() == spec_.output_dim && d_out.cols() == tape->out.back().cols());
  COL_CHECK(d_side == nullptr || spec_.side_input_dim > 0);
  // Lowest layer whose input gradient is needed.
  int lowest = 0;
  if (grads == nullptr && d_input == nullptr) lowest = spec_.side_input_layer;
  tape->delta.resize(static_cast<size_t>(layers));
  tape->delta.back() = d_out;
  for (int k = layers - 1; k >= lowest; --k) {
    const auto uk = static_cast<size_t>(k);
    Matrix& delta = tape->delta[uk];
    MultiplyByDerivative(spec_.LayerActivation(k), tape->out[uk], &delta);
    const auto& w = params_.w[uk];
    const int main = spec_.MainInputWidth(k);
    const bool has_side = spec_.side_input_dim > 0 && k == spec_.side_input_layer;
    const Matrix& in = k == 0 ? tape->input : tape->out[uk - 1];
    if (grads != nullptr) {
      grads->w[uk].leftCols(main).noalias() = delta * in.transpose();
      if (has_side) {
        grads->w[uk].rightCols(spec_.side_input_dim).noalias() = delta * tape->side.transpose();
      }
      grads->b[uk].noalias() = delta.rowwise().sum();
    }
    if (has_side && d_side != nullptr) {
      d_side->noalias() = w.rightCols(spec_.side_input_dim).transpose() * delta;
    }
    if (k == 0) {
      if (d_input != nullptr) d_input->noalias() = w.leftCols(main).transpose() * delta;
    } else if (k > lowest) {
      tape->delta[uk - 1].noalias() = w.leftCols(main).transpose() * delta;
    }
  }
}

void Mlp::ForwardTangent(const MlpTape& tape, const MlpParams& direction, Matrix* d_out) const {
  const int layers = spec_.num_layers();
  COL_CHECK(static_cast<int>(tape.out.size()) == layers);
  COL_CHECK(static_cast<int>(direction.w.size()) == layers);
  Matrix tangent;  // d(input of layer k) along `direction`; none for layer 0
  for (int k = 0; k < layers; ++k) {
    const auto uk = static_cast<size_t>(k);
    const auto& w = params_.w[uk];
    const auto& dw = direction.w[uk];
    COL_CHECK(dw.rows() == w.rows() && dw.cols() == w.cols());
    const int main = spec_.MainInputWidth(k);
    const Matrix& in = k == 0 ? tape.input : tape.out[uk - 1];
    Matrix dz = dw.leftCols(main) * in;
    dz.colwise() += direction.b[uk];
    if (k > 0) dz.noalias() += w.leftCols(main) * tangent;
    if (spec_.side_input_dim > 0 && k == spec_.side_input_layer) {
      dz.noalias() += dw.rightCols(spec_.side_input_dim) * tape.side;
    }
    MultiplyByDerivative(spec_.LayerActivation(k), tape.out[uk], &dz);
    tangent = std::move(dz);
  }
  *d_out = std::move(tangent);
}

int Mlp::ScratchSize() const {
  int widest = spec_.output_dim;
  for (int h : spec_.hidden) widest = std::max(widest, h);
  // Each half starts on a 64-byte boundary when the scratch does (see ForwardOne).
  widest = (widest + 15) / 16 * 16;
  return 2 * widest;
}

void Mlp::ForwardOne(const float* x, const float* side, float* y, float* scratch) const {
  const int layers = spec_.num_layers();
  const int half = ScratchSize() / 2;
  const float* in = x;
  for (int k = 0; k < layers; ++k) {
    const auto uk = static_cast<size_t>(k);
    const auto& w = params_.w[uk];
    const int main = spec_.MainInputWidth(k);
    // Every layer, the last included, writes into the scratch: Eigen peels
    // unaligned heads of a product with scalar code that rounds differently from
    // its FMA packets, so results would depend on where the caller's buffers
    // happen to lie (and differ between processes under ASLR).
    float* out_buf = scratch + (k % 2) * half;
    Eigen::Map<Vector> z(out_buf, w.rows());
    z.noalias() = w.leftCols(main) * Eigen::Map<const Vector>(in, main);
    if (spec_.side_input_dim > 0 && k == spec_.side_input_layer) {
      COL_CHECK(side != nullptr);
      z.noalias() +=
          w.rightCols(spec_.side_input_dim) * Eigen::Map<const Vector>(side, spec_.side_input_dim);
    }
    z += params_.b[uk];
    Activate(spec_.LayerActivation(k), z);
    in = out_buf;
  }
  std::copy_n(in, spec_.output_dim, y);
}

void PolyakUpdate(const Mlp& source, float tau, Mlp* target) {
  COL_CHECK(source.spec().Architecture() == target->spec().Architecture());
  MlpParams& t = target->mutable_params();
  const MlpParams& s = source.params();
  for (size_t k = 0; k < t.w.size(); ++k) {
    t.w[k] = (1.0f - tau) * t.w[k] + tau * s.w[k];
    t.b[k] = (1.0f - tau) * t.b[k] + tau * s.b[k];
  }
}

double HalfSquaredWeightNorm(const MlpParams& params) {
  double sum = 0.0;
  for (const auto& w : params.w) sum += static_cast<double>(w.squaredNorm());
  return 0.5 * sum;
}

}  // namespace col::learner::nn
