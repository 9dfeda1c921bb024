// PyEnvironment: a Python object with gymnasium's reset/step API behind col's
// C++ Environment interface, so col's own EnvironmentLoop, adders and DDS
// clients run it (col.RemoteActor). Every call takes the GIL for the Python
// part. Not thread-safe: one owner (the actor's stepping thread), as every
// Environment.
//
// A Python exception, a bad return value or a pending signal (Ctrl-C) inside
// reset or step is kept in the shared PyFailure and sets its stop flag: the
// actor then stops in order and the caller re-raises the first failure.
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>
#include <exception>

#include "envsim/environment.h"
#include "idl/base/mutex.h"
#include "idl/base/thread_annotations.h"

namespace col::py {

// The first failure of any PyEnvironment of one actor. Safe for concurrent use.
class PyFailure {
 public:
  explicit PyFailure(std::atomic<bool>* stop) : stop_(stop) {}
  // Keeps `error` if it is the first, and asks the actor to stop.
  void Set(std::exception_ptr error) COL_EXCLUDES(mu_);
  // The first failure (null: none).
  std::exception_ptr error() const COL_EXCLUDES(mu_);

 private:
  std::atomic<bool>* stop_;
  mutable Mutex mu_;
  std::exception_ptr error_ COL_GUARDED_BY(mu_);
};

class PyEnvironment : public envsim::Environment {
 public:
  // `env` has reset(seed=...) -> (obs, info) and step(action) -> (obs, reward,
  // terminated, truncated, info); `spec` is what col knows of it (dims, bounds,
  // time limit: a step that reaches max_episode_steps is truncated if the object
  // did not end it). REQUIRES: the GIL is held; `failure` outlives this.
  PyEnvironment(pybind11::object env, EnvironmentSpec spec, PyFailure* failure);
  ~PyEnvironment() override;
  PyEnvironment(const PyEnvironment&) = delete;
  PyEnvironment& operator=(const PyEnvironment&) = delete;

  const EnvironmentSpec& spec() const override { return spec_; }
  void Reset(uint64_t seed, std::span<float> obs) override;
  envsim::StepResult Step(std::span<const float> action, std::span<float> obs) override;

 private:
  // Copies a Python observation into `obs`; throws (TypeError / ValueError) when it
  // does not fit the spec or is not finite.
  void CopyObs(const pybind11::handle& value, std::span<float> obs) const;

  pybind11::object env_;
  EnvironmentSpec spec_;
  PyFailure* failure_;
  int steps_ = 0;
};

}  // namespace col::py
