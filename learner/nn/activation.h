// Element-wise activation functions of the MLP layers, and their names in
// architecture strings and configs. Plain values: thread-safe.
#pragma once

#include <string_view>

#include "idl/base/status.h"

namespace col::learner::nn {

enum class Activation {
  kIdentity,
  kRelu,
  kElu,  // alpha = 1
  kTanh,
};

// "identity", "relu", "elu" or "tanh".
const char* ActivationName(Activation activation);

// Inverse of ActivationName; an unknown name is an InvalidArgument error.
Result<Activation> ParseActivation(std::string_view name);

}  // namespace col::learner::nn
