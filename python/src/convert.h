// The binding edge: col::Status becomes a Python exception here, once, and numpy
// arrays are checked (dtype, shape, finiteness) and copied into float32 before
// any C++ sees them. Free functions: call them with the GIL held.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "idl/base/status.h"
#include "idl/core/environment_spec.h"

namespace col::py {

namespace pyb = pybind11;

// Raises the Python exception for a non-ok `status` (no-op when ok):
// InvalidArgument, OutOfRange and FailedPrecondition -> ValueError; NotFound ->
// FileNotFoundError when `file` is set, else LookupError; DataLoss ->
// col.DataLossError (a ValueError); everything else -> RuntimeError. The message
// is the status's.
void ThrowIfError(const Status& status, bool file = false);

template <typename T>
T ValueOrThrow(Result<T> result, bool file = false) {
  ThrowIfError(result.status(), file);
  return std::move(result).value();
}

// Registers col.DataLossError on `m`.
void RegisterErrors(pyb::module_& m);

// `value` as a C-contiguous float32 array of exactly `shape` (-1: any length in
// that axis), with every value finite. Accepts any array-like of real numbers
// (float or integer dtypes); raises TypeError for other dtypes (bool, complex,
// object, strings) and ValueError, naming `what`, for a wrong shape or a NaN/Inf.
pyb::array_t<float> ToFloatArray(const pyb::handle& value, const std::vector<pyb::ssize_t>& shape,
                                 const std::string& what);

// A new float32 numpy array of `shape` holding a copy of `data`.
pyb::array_t<float> NewArray(const float* data, const std::vector<pyb::ssize_t>& shape);

// The spec as a dict: name, obs_dim, action_dim, action_low, action_high,
// max_episode_steps, steps_per_second.
pyb::dict SpecDict(const EnvironmentSpec& spec);

}  // namespace col::py
