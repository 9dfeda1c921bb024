#include "learner/nn/policy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "learner/nn/mlp.h"
#include "learner/nn/snapshot.h"

namespace col::learner::nn {
namespace {

// The parameter count of `spec` (weights and biases) is at most `limit`: lets a
// snapshot from the wire be refused before its architecture is allocated.
bool ParametersAtMost(const MlpSpec& spec, int64_t limit) {
  int64_t total = 0;
  for (int k = 0; k < spec.num_layers(); ++k) {
    const int64_t out = spec.OutputWidth(k);
    const int64_t in = spec.InputWidth(k);
    // out, in < 2^31: neither product nor sum overflows before the comparison.
    total += out * in + out;
    if (total > limit) return false;
  }
  return true;
}

}  // namespace

Result<MlpSpec> ParseArchitecture(std::string_view architecture) {
  const std::string text(architecture);
  const auto bad = [&](const std::string& why) {
    return InvalidArgument("architecture '" + text + "': " + why);
  };
  std::istringstream in(text);
  std::string kind, widths, hidden_act, out_act, side_word, side;
  in >> kind >> widths >> hidden_act >> out_act;
  if (kind != "mlp" || out_act.empty()) return bad("expected 'mlp <w0-w1-...> <act> <act>'");
  std::vector<int> w;
  std::istringstream ws(widths);
  for (std::string part; std::getline(ws, part, '-');) {
    int v = 0;
    try {
      v = std::stoi(part);
    } catch (...) {
      return bad("width '" + part + "' is not a number");
    }
    if (v <= 0) return bad("width '" + part + "' is not positive");
    w.push_back(v);
  }
  if (w.size() < 2) return bad("needs at least input and output widths");
  MlpSpec spec;
  spec.input_dim = w.front();
  spec.output_dim = w.back();
  spec.hidden.assign(w.begin() + 1, w.end() - 1);
  COL_ASSIGN_OR_RETURN(spec.hidden_activation, ParseActivation(hidden_act));
  COL_ASSIGN_OR_RETURN(spec.output_activation, ParseActivation(out_act));
  if (in >> side_word) {
    if (side_word != "side" || !(in >> side)) return bad("expected 'side <dim>@<layer>'");
    const auto pos = side.find('@');
    if (pos == std::string::npos) return bad("expected 'side <dim>@<layer>'");
    try {
      spec.side_input_dim = std::stoi(side.substr(0, pos));
      spec.side_input_layer = std::stoi(side.substr(pos + 1));
    } catch (...) {
      return bad("side input '" + side + "' is not <dim>@<layer>");
    }
    if (spec.side_input_dim <= 0 || spec.side_input_layer < 0 ||
        spec.side_input_layer >= spec.num_layers()) {
      return bad("side input '" + side + "' is out of range");
    }
  }
  if (spec.Architecture() != text) return bad("not in canonical form");
  return spec;
}

PolicyNetwork::PolicyNetwork(std::unique_ptr<Mlp> mlp, std::string net)
    : mlp_(std::move(mlp)),
      net_(std::move(net)),
      architecture_(mlp_->spec().Architecture()),
      scratch_(static_cast<float*>(std::aligned_alloc(
          64,
          (static_cast<size_t>(mlp_->ScratchSize() + mlp_->spec().input_dim) * sizeof(float) + 63) /
              64 * 64))) {
  COL_CHECK(scratch_ != nullptr);
}

PolicyNetwork::~PolicyNetwork() = default;

Result<std::unique_ptr<PolicyNetwork>> PolicyNetwork::FromSnapshot(const WeightSnapshot& snapshot,
                                                                   std::string_view net) {
  COL_ASSIGN_OR_RETURN(MlpSpec spec, ParseArchitecture(snapshot.architecture()));
  if (spec.side_input_dim != 0) {
    return InvalidArgument("architecture '" + snapshot.architecture() +
                           "' has a side input: not a policy network");
  }
  // The tensors must hold every parameter: checked before allocating, so an
  // architecture of a few bytes cannot ask for gigabytes.
  int64_t values = 0;
  for (const Tensor& t : snapshot.tensors()) values += t.data_size();
  if (!ParametersAtMost(spec, values)) {
    return InvalidArgument("architecture '" + snapshot.architecture() + "' needs more than the " +
                           std::to_string(values) + " values the snapshot's tensors hold");
  }
  auto mlp = std::make_unique<Mlp>(spec);
  auto policy = std::unique_ptr<PolicyNetwork>(new PolicyNetwork(std::move(mlp), std::string(net)));
  COL_RETURN_IF_ERROR(policy->Load(snapshot));
  return policy;
}

Status PolicyNetwork::Load(const WeightSnapshot& snapshot) {
  const int stds = snapshot.action_log_std_size();
  if (stds != 0 && stds != action_dim()) {
    return InvalidArgument("snapshot: action_log_std has " + std::to_string(stds) +
                           " values, expected 0 or " + std::to_string(action_dim()));
  }
  COL_RETURN_IF_ERROR(nn::FromSnapshot(snapshot, net_, mlp_.get()));
  obs_clip_ = snapshot.obs_clip();
  action_std_.clear();
  for (float v : snapshot.action_log_std()) action_std_.push_back(std::exp(v));
  return Status::Ok();
}

void PolicyNetwork::Act(std::span<const float> obs, std::span<float> action) {
  COL_CHECK(static_cast<int>(obs.size()) == obs_dim());
  COL_CHECK(static_cast<int>(action.size()) == action_dim());
  // The input is copied behind the aligned scratch, so nothing depends on where
  // the caller's obs lies.
  float* in = scratch_.get() + mlp_->ScratchSize();
  std::copy(obs.begin(), obs.end(), in);
  if (obs_clip_ > 0.0f) ClipObservations(std::span<float>(in, obs.size()), obs_clip_);
  mlp_->ForwardOne(in, nullptr, action.data(), scratch_.get());
}

void ClipObservations(std::span<float> obs, float clip) {
  for (float& v : obs) v = std::clamp(v, -clip, clip);
}

int PolicyNetwork::obs_dim() const { return mlp_->spec().input_dim; }
int PolicyNetwork::action_dim() const { return mlp_->spec().output_dim; }

}  // namespace col::learner::nn
