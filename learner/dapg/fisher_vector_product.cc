#include "learner/dapg/fisher_vector_product.h"

#include "idl/base/status.h"

namespace col::learner {

FisherVectorProduct::FisherVectorProduct(const GaussianPolicy& policy, const nn::Matrix& obs)
    : policy_(policy),
      inv_var_((-2.0f * policy.log_std().array()).exp().matrix()),
      grads_(nn::MlpParams::Zeros(policy.mean().spec())) {
  COL_CHECK(obs.cols() > 0);
  policy_.mean().Forward(obs, nn::Matrix(), &tape_);
}

FlatVector FisherVectorProduct::operator()(const FlatVector& v) {
  COL_CHECK(v.size() == policy_.NumParameters());
  const auto n = static_cast<float>(tape_.input.cols());
  nn::Matrix jv;
  policy_.mean().ForwardTangent(tape_, policy_.MeanPart(v), &jv);
  jv.array().colwise() *= inv_var_.array() / n;
  policy_.mean().Backward(&tape_, jv, &grads_, nullptr, nullptr);
  const Eigen::Index m = policy_.log_std().size();
  return Flatten(grads_, 2.0 * v.tail(m));
}

}  // namespace col::learner
