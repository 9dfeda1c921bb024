// A multi-layer perceptron of dense layers on Eigen (float32), with batched
// forward/backward passes and an allocation-free single-sample forward.
// Included only by the learner's own sources (it pulls in Eigen); actors use
// learner/nn/policy.h. An Mlp is a plain value: concurrent const use is safe,
// mutation needs one owner. A tape belongs to one caller at a time.
//
// Layout: a batch is a column-major matrix with one sample per column
// (features x batch), which is exactly a row-major [batch][features] buffer.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "learner/nn/activation.h"

namespace col::learner::nn {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
using Vector = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using RowVector = Eigen::Matrix<float, 1, Eigen::Dynamic>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;

// The shape of an MLP. A "side input" (the critic's action) is appended to the
// input of layer `side_input_layer`: 0 joins it with the observation, 1 joins it
// with the first hidden layer's output (the authors' critic).
struct MlpSpec {
  int input_dim = 0;
  std::vector<int> hidden;  // hidden layer widths
  int output_dim = 0;
  Activation hidden_activation = Activation::kElu;
  Activation output_activation = Activation::kIdentity;
  int side_input_dim = 0;    // 0 = no side input
  int side_input_layer = 0;  // layer whose input gets the side input appended

  int num_layers() const { return static_cast<int>(hidden.size()) + 1; }
  // Output width of layer k.
  int OutputWidth(int k) const;
  // Width of layer k's main input (excluding the side input).
  int MainInputWidth(int k) const;
  // Total input width of layer k's weight matrix.
  int InputWidth(int k) const;
  Activation LayerActivation(int k) const;
  // e.g. "mlp 8-128-128-128-2 elu tanh", or "... side 2@1" with a side input.
  std::string Architecture() const;
};

// Weights (or gradients, or Adam moments) of every layer: w[k] is
// OutputWidth(k) x InputWidth(k) (side-input columns last), b[k] has
// OutputWidth(k) entries.
struct MlpParams {
  std::vector<Matrix> w;
  std::vector<Vector> b;

  // Zero-filled params shaped for `spec`.
  static MlpParams Zeros(const MlpSpec& spec);
  void SetZero();
  int64_t NumParameters() const;
};

// Activations cached by a batched forward pass for the backward pass. Reusing a
// tape across calls with the same batch size allocates nothing.
struct MlpTape {
  Matrix input;               // input_dim x n
  Matrix side;                // side_input_dim x n
  std::vector<Matrix> out;    // out[k]: post-activation output of layer k
  std::vector<Matrix> delta;  // backward: dL/d(pre-activation) of layer k
};

class Mlp {
 public:
  // All weights zero; call Initialize or load a snapshot.
  explicit Mlp(MlpSpec spec);

  // The paper code's initialisation: hidden layers (weights and biases)
  // U(-1/sqrt(fan_in), 1/sqrt(fan_in)), output layer U(-3e-3, 3e-3).
  void Initialize(std::mt19937_64& rng);

  const MlpSpec& spec() const { return spec_; }
  const MlpParams& params() const { return params_; }
  MlpParams& mutable_params() { return params_; }

  // Batched forward. x is input_dim x n; side is side_input_dim x n (pass an
  // empty matrix when there is no side input). Returns tape->out.back().
  const Matrix& Forward(ConstMatrixRef x, ConstMatrixRef side, MlpTape* tape) const;

  // Backward pass of the forward recorded in `tape`, from d_out = dL/d(output)
  // (output_dim x n). Each of `grads` (overwritten), `d_side` and `d_input` may
  // be null to skip that work; without grads and d_input the pass stops at the
  // side-input layer.
  void Backward(MlpTape* tape, ConstMatrixRef d_out, MlpParams* grads, Matrix* d_side,
                Matrix* d_input) const;

  // Forward-mode derivative of the forward recorded in `tape` (a Jacobian-vector
  // product): d_out = d(output)/d(params) . direction, output_dim x n, for a
  // parameter direction shaped like params(). With Backward it gives
  // Gauss-Newton (Fisher) products without forming a matrix (learner/dapg).
  void ForwardTangent(const MlpTape& tape, const MlpParams& direction, Matrix* d_out) const;

  // Single sample, allocation-free: x has input_dim floats, side side_input_dim
  // (or null), y receives output_dim floats; scratch holds ScratchSize() floats and
  // should be 64-byte aligned for results that do not depend on its address.
  void ForwardOne(const float* x, const float* side, float* y, float* scratch) const;
  int ScratchSize() const;

 private:
  MlpSpec spec_;
  MlpParams params_;
};

// target = (1 - tau) * target + tau * source, for every weight and bias.
// REQUIRES: both have the same spec.
void PolyakUpdate(const Mlp& source, float tau, Mlp* target);

// sum over weight matrices (not biases) of W^2 / 2; its gradient is W.
double HalfSquaredWeightNorm(const MlpParams& params);

}  // namespace col::learner::nn
