#include "python/src/py_environment.h"

#include <pybind11/numpy.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "python/src/convert.h"

namespace col::py {

void PyFailure::Set(std::exception_ptr error) {
  {
    MutexLock lock(&mu_);
    if (!error_) error_ = std::move(error);
  }
  stop_->store(true);
}

std::exception_ptr PyFailure::error() const {
  MutexLock lock(&mu_);
  return error_;
}

PyEnvironment::PyEnvironment(pybind11::object env, EnvironmentSpec spec, PyFailure* failure)
    : env_(std::move(env)), spec_(std::move(spec)), failure_(failure) {}

PyEnvironment::~PyEnvironment() {
  pybind11::gil_scoped_acquire gil;
  env_ = pybind11::object();
}

void PyEnvironment::CopyObs(const pybind11::handle& value, std::span<float> obs) const {
  pyb::array_t<float> a = ToFloatArray(value, {spec_.obs_dim}, "observation of the Python env");
  std::copy(a.data(), a.data() + a.size(), obs.begin());
}

void PyEnvironment::Reset(uint64_t seed, std::span<float> obs) {
  std::fill(obs.begin(), obs.end(), 0.0f);
  steps_ = 0;
  pybind11::gil_scoped_acquire gil;
  try {
    if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
    pybind11::object r = env_.attr("reset")(pybind11::arg("seed") = seed);
    if (pybind11::isinstance<pybind11::tuple>(r)) {
      const pybind11::tuple t = r.cast<pybind11::tuple>();
      if (t.size() != 2) throw pybind11::type_error("reset() must return (obs, info)");
      CopyObs(t[0], obs);
    } else {
      CopyObs(r, obs);
    }
  } catch (...) {
    failure_->Set(std::current_exception());
  }
}

envsim::StepResult PyEnvironment::Step(std::span<const float> action, std::span<float> obs) {
  envsim::StepResult result;
  ++steps_;
  pybind11::gil_scoped_acquire gil;
  try {
    if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
    pybind11::object r =
        env_.attr("step")(NewArray(action.data(), {static_cast<pyb::ssize_t>(action.size())}));
    if (!pybind11::isinstance<pybind11::tuple>(r) || pybind11::len(r) != 5) {
      throw pybind11::type_error(
          "step() must return (obs, reward, terminated, truncated, info) as gymnasium does");
    }
    const pybind11::tuple t = r.cast<pybind11::tuple>();
    CopyObs(t[0], obs);
    const double reward = t[1].cast<double>();
    if (!std::isfinite(reward)) {
      throw pybind11::value_error("step() returned reward " + std::to_string(reward));
    }
    result.reward = static_cast<float>(reward);
    result.terminated = t[2].cast<bool>();
    result.truncated = !result.terminated && t[3].cast<bool>();
  } catch (...) {
    failure_->Set(std::current_exception());
    result.terminated = true;
    result.end = END_ABORTED;
    return result;
  }
  if (!result.terminated && spec_.max_episode_steps > 0 && steps_ >= spec_.max_episode_steps) {
    result.truncated = true;
  }
  if (result.truncated) result.end = END_TIME_LIMIT;
  return result;
}

}  // namespace col::py
