#include "learner/nn/activation.h"

#include <string>

namespace col::learner::nn {

const char* ActivationName(Activation activation) {
  switch (activation) {
    case Activation::kIdentity:
      return "identity";
    case Activation::kRelu:
      return "relu";
    case Activation::kElu:
      return "elu";
    case Activation::kTanh:
      return "tanh";
  }
  return "unknown";
}

Result<Activation> ParseActivation(std::string_view name) {
  for (Activation a :
       {Activation::kIdentity, Activation::kRelu, Activation::kElu, Activation::kTanh}) {
    if (name == ActivationName(a)) return a;
  }
  return InvalidArgument("unknown activation '" + std::string(name) +
                         "' (expected identity, relu, elu or tanh)");
}

}  // namespace col::learner::nn
