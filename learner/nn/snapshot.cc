#include "learner/nn/snapshot.h"

#include <fmt/format.h>

#include <cmath>
#include <string>

namespace col::learner::nn {
namespace {

// Strings here are formatted with fmt, not std::string's operator+: GCC 12 at -O3 raises a
// false -Wrestrict on "literal" + std::string (GCC PR105651), which fails the portable build.
std::string TensorName(std::string_view net, size_t layer, const char* kind) {
  return fmt::format("{}/{}/{}", net, layer, kind);
}

const Tensor* FindTensor(const google::protobuf::RepeatedPtrField<Tensor>& tensors,
                         const std::string& name) {
  for (const Tensor& t : tensors) {
    if (t.name() == name) return &t;
  }
  return nullptr;
}

std::string ShapeString(const Tensor& t) { return fmt::format("[{}]", fmt::join(t.shape(), ",")); }

}  // namespace

void AppendTensors(const MlpParams& params, std::string_view net,
                   google::protobuf::RepeatedPtrField<Tensor>* tensors) {
  for (size_t k = 0; k < params.w.size(); ++k) {
    const Matrix& w = params.w[k];
    Tensor* tw = tensors->Add();
    tw->set_name(TensorName(net, k, "w"));
    tw->add_shape(static_cast<uint32_t>(w.rows()));
    tw->add_shape(static_cast<uint32_t>(w.cols()));
    tw->mutable_data()->Resize(static_cast<int>(w.size()), 0.0f);
    Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        tw->mutable_data()->mutable_data(), w.rows(), w.cols()) = w;
    const Vector& b = params.b[k];
    Tensor* tb = tensors->Add();
    tb->set_name(TensorName(net, k, "b"));
    tb->add_shape(static_cast<uint32_t>(b.size()));
    tb->mutable_data()->Add(b.data(), b.data() + b.size());
  }
}

Status ReadTensors(const google::protobuf::RepeatedPtrField<Tensor>& tensors, std::string_view net,
                   MlpParams* params) {
  // Validate everything before writing anything.
  std::vector<const Tensor*> found;
  for (size_t k = 0; k < params->w.size(); ++k) {
    const Matrix& w = params->w[k];
    const Vector& b = params->b[k];
    for (const char* kind : {"w", "b"}) {
      const std::string name = TensorName(net, k, kind);
      const Tensor* t = FindTensor(tensors, name);
      if (t == nullptr)
        return InvalidArgument(fmt::format("weights: tensor '{}' is missing", name));
      const bool is_w = kind[0] == 'w';
      const bool shape_ok =
          is_w ? (t->shape_size() == 2 && t->shape(0) == w.rows() && t->shape(1) == w.cols())
               : (t->shape_size() == 1 && t->shape(0) == b.size());
      const auto expected = static_cast<int>(is_w ? w.size() : b.size());
      if (!shape_ok || t->data_size() != expected) {
        return InvalidArgument(fmt::format(
            "weights: tensor '{}' has shape {} and {} values, expected {}", name, ShapeString(*t),
            t->data_size(),
            is_w ? fmt::format("[{},{}]", w.rows(), w.cols()) : fmt::format("[{}]", b.size())));
      }
      found.push_back(t);
    }
  }
  for (size_t k = 0; k < params->w.size(); ++k) {
    Matrix& w = params->w[k];
    w = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        found[2 * k]->data().data(), w.rows(), w.cols());
    params->b[k] = Eigen::Map<const Vector>(found[2 * k + 1]->data().data(), params->b[k].size());
  }
  return Status::Ok();
}

WeightSnapshot ToSnapshot(const Mlp& mlp, std::string_view net) {
  WeightSnapshot s;
  s.set_architecture(mlp.spec().Architecture());
  AppendTensors(mlp.params(), net, s.mutable_tensors());
  return s;
}

Status FromSnapshot(const WeightSnapshot& snapshot, std::string_view net, Mlp* mlp) {
  const std::string expected = mlp->spec().Architecture();
  if (snapshot.architecture() != expected) {
    return FailedPrecondition(
        fmt::format("weights for '{}' have architecture '{}', this network is '{}'", net,
                    snapshot.architecture(), expected));
  }
  return ReadTensors(snapshot.tensors(), net, &mlp->mutable_params());
}

void SaveAdam(const Adam& adam, std::string_view net, AdamState* out) {
  out->set_t(adam.t());
  AppendTensors(adam.m(), net, out->mutable_m());
  AppendTensors(adam.v(), net, out->mutable_v());
}

Status LoadAdam(const AdamState& in, std::string_view net, const MlpSpec& spec, Adam* adam) {
  MlpParams m = MlpParams::Zeros(spec);
  MlpParams v = MlpParams::Zeros(spec);
  COL_RETURN_IF_ERROR(ReadTensors(in.m(), net, &m).WithContext("adam m"));
  COL_RETURN_IF_ERROR(ReadTensors(in.v(), net, &v).WithContext("adam v"));
  adam->Restore(in.t(), std::move(m), std::move(v));
  return Status::Ok();
}

Result<uint64_t> ReadCounter(const LearnerCheckpoint& checkpoint, std::string_view name) {
  const auto it = checkpoint.counters().find(std::string(name));
  if (it == checkpoint.counters().end()) return uint64_t{0};
  const double v = it->second;
  constexpr double kMax = 9007199254740992.0;  // 2^53: every whole number below is exact
  if (!(v >= 0 && v <= kMax) || v != std::floor(v)) {
    return DataLoss(fmt::format("counter '{}' is {}, not a count", name, v));
  }
  return static_cast<uint64_t>(v);
}

}  // namespace col::learner::nn
