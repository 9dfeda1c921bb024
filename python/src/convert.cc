#include "python/src/convert.h"

#include <cmath>

namespace col::py {
namespace {

pyb::object& DataLossErrorType() {
  static pyb::object* type = nullptr;
  if (type == nullptr) type = new pyb::object();  // lives as long as the interpreter
  return *type;
}

std::string ShapeText(const std::vector<pyb::ssize_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    s += shape[i] < 0 ? std::string("n") : std::to_string(shape[i]);
  }
  return s + (shape.size() == 1 ? ",)" : ")");
}

}  // namespace

void RegisterErrors(pyb::module_& m) {
  DataLossErrorType() = pyb::reinterpret_borrow<pyb::object>(
      PyErr_NewExceptionWithDoc("col.DataLossError", "A damaged or truncated file (a ValueError).",
                                PyExc_ValueError, nullptr));
  m.attr("DataLossError") = DataLossErrorType();
}

void ThrowIfError(const Status& status, bool file) {
  if (status.ok()) return;
  const std::string& msg = status.message();
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kOutOfRange:
    case StatusCode::kFailedPrecondition:
      throw pyb::value_error(msg);
    case StatusCode::kNotFound:
      if (file) {
        PyErr_SetString(PyExc_FileNotFoundError, msg.c_str());
        throw pyb::error_already_set();
      }
      throw pyb::key_error(msg);
    case StatusCode::kDataLoss:
      PyErr_SetString(DataLossErrorType().ptr(), msg.c_str());
      throw pyb::error_already_set();
    default:
      throw std::runtime_error(status.ToString());
  }
}

pyb::array_t<float> ToFloatArray(const pyb::handle& value, const std::vector<pyb::ssize_t>& shape,
                                 const std::string& what) {
  pyb::array any = pyb::array::ensure(value);
  if (!any) throw pyb::type_error(what + ": expected an array of numbers");
  const char kind = any.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw pyb::type_error(what + ": expected a float32 array (real numbers), got dtype " +
                          std::string(pyb::str(any.dtype())));
  }
  auto a = pyb::array_t<float, pyb::array::c_style | pyb::array::forcecast>::ensure(any);
  if (!a) throw pyb::type_error(what + ": cannot be converted to float32");
  bool fits = a.ndim() == static_cast<pyb::ssize_t>(shape.size());
  for (size_t i = 0; fits && i < shape.size(); ++i) {
    fits = shape[i] < 0 || a.shape(static_cast<pyb::ssize_t>(i)) == shape[i];
  }
  if (!fits) {
    std::vector<pyb::ssize_t> got(a.shape(), a.shape() + a.ndim());
    throw pyb::value_error(what + ": shape " + ShapeText(got) + ", expected " + ShapeText(shape));
  }
  const float* p = a.data();
  for (pyb::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(p[i])) {
      throw pyb::value_error(what + ": value " + std::to_string(i) + " is " + std::to_string(p[i]) +
                             " (NaN and Inf are refused)");
    }
  }
  return a;
}

pyb::array_t<float> NewArray(const float* data, const std::vector<pyb::ssize_t>& shape) {
  pyb::array_t<float> a(shape);
  std::copy(data, data + a.size(), a.mutable_data());
  return a;
}

pyb::dict SpecDict(const EnvironmentSpec& spec) {
  pyb::dict d;
  d["name"] = spec.name;
  d["obs_dim"] = spec.obs_dim;
  d["action_dim"] = spec.action_dim;
  d["action_low"] = NewArray(spec.action_low.data(), {spec.action_dim});
  d["action_high"] = NewArray(spec.action_high.data(), {spec.action_dim});
  d["max_episode_steps"] = spec.max_episode_steps;
  d["steps_per_second"] = spec.steps_per_second;
  return d;
}

}  // namespace col::py
