// col._col.Env, VecEnv and Expert: the registry's environments and scripted
// experts with numpy in and out. Each object is not thread-safe (one owner, as
// the C++ classes it wraps); the GIL is released while C++ steps.
#include <pybind11/stl.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "envsim/environment.h"
#include "envsim/environment_batch.h"
#include "envsim/expert.h"
#include "envsim/external_spec.h"
#include "envsim/render/renderer.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"

namespace col::py {
namespace {

// One environment and its episode's state (for render's heads-up line and the
// step-after-end check the C++ interface leaves to its caller).
class PyEnv {
 public:
  explicit PyEnv(const std::string& name)
      : env_(ValueOrThrow(envsim::MakeEnvironment(name))),
        obs_(static_cast<size_t>(env_->spec().obs_dim)) {}

  const EnvironmentSpec& spec() const { return env_->spec(); }

  pyb::array_t<float> Reset(uint64_t seed) {
    {
      pyb::gil_scoped_release nogil;
      env_->Reset(seed, obs_);
    }
    running_ = true;
    hud_ = {};
    seed_ = seed;
    return NewArray(obs_.data(), {spec().obs_dim});
  }

  pyb::tuple Step(const pyb::handle& action) {
    if (!running_) {
      throw pyb::value_error("step() before reset() or after the episode ended: call reset()");
    }
    pyb::array_t<float> a = ToFloatArray(action, {spec().action_dim}, "action");
    envsim::StepResult r;
    {
      pyb::gil_scoped_release nogil;
      r = env_->Step(std::span<const float>(a.data(), static_cast<size_t>(a.size())), obs_);
    }
    running_ = !r.terminated && !r.truncated;
    hud_.step += 1;
    hud_.episode_return += r.reward;
    hud_.action.assign(a.data(), a.data() + a.size());
    if (!running_) hud_.note = envsim::EndReasonName(r.end);
    return pyb::make_tuple(NewArray(obs_.data(), {spec().obs_dim}), r.reward, r.terminated,
                           r.truncated, std::string(envsim::EndReasonName(r.end)));
  }

  pyb::array Render() {
    if (!renderer_) renderer_ = ValueOrThrow(envsim::MakeRenderer(spec().name));
    envsim::Image image;
    {
      pyb::gil_scoped_release nogil;
      ThrowIfError(renderer_->Render(*env_, hud_, &image));
    }
    pyb::array_t<uint8_t> out({image.height, image.width, 3});
    std::copy(image.rgb.begin(), image.rgb.end(), out.mutable_data());
    return out;
  }

  int64_t episode_step() const { return hud_.step; }
  double episode_return() const { return hud_.episode_return; }
  uint64_t seed() const { return seed_; }

 private:
  std::unique_ptr<envsim::Environment> env_;
  std::unique_ptr<envsim::Renderer> renderer_;
  std::vector<float> obs_;
  bool running_ = false;
  envsim::HeadsUp hud_;
  uint64_t seed_ = 0;
};

// n environments of one kind stepped in one call (envsim::EnvironmentBatch):
// an episode that ends is reset at once with the next seed of the stream.
class PyVecEnv {
 public:
  PyVecEnv(std::string name, int n) : name_(std::move(name)), n_(n) {
    if (n < 1) throw pyb::value_error("make_vec: n must be >= 1, got " + std::to_string(n));
    Make(0);
  }

  const EnvironmentSpec& spec() const { return batch_->spec(); }
  int size() const { return n_; }

  pyb::array_t<float> Reset(uint64_t seed) {
    Make(seed);
    return NewArray(batch_->obs().data(), {n_, spec().obs_dim});
  }

  pyb::tuple Step(const pyb::handle& actions) {
    pyb::array_t<float> a = ToFloatArray(actions, {n_, spec().action_dim}, "actions");
    {
      pyb::gil_scoped_release nogil;
      batch_->Step(std::span<const float>(a.data(), static_cast<size_t>(a.size())));
    }
    pyb::array_t<float> reward(n_);
    pyb::array_t<bool> terminated(n_), truncated(n_), reset(n_);
    pyb::array_t<uint64_t> seeds(n_);
    pyb::array_t<int> lengths(n_);
    pyb::array_t<double> returns(n_);
    for (int i = 0; i < n_; ++i) {
      const envsim::BatchStepInfo& info = batch_->infos()[static_cast<size_t>(i)];
      reward.mutable_at(i) = info.step.reward;
      terminated.mutable_at(i) = info.step.terminated;
      truncated.mutable_at(i) = info.step.truncated;
      reset.mutable_at(i) = info.reset;
      seeds.mutable_at(i) = info.episode_seed;
      lengths.mutable_at(i) = info.episode_length;
      returns.mutable_at(i) = info.episode_return;
    }
    pyb::dict infos;
    infos["final_observation"] = NewArray(batch_->next_obs().data(), {n_, spec().obs_dim});
    infos["episode_seed"] = seeds;
    infos["episode_length"] = lengths;
    infos["episode_return"] = returns;
    infos["reset"] = reset;
    return pyb::make_tuple(NewArray(batch_->obs().data(), {n_, spec().obs_dim}), reward, terminated,
                           truncated, infos);
  }

 private:
  void Make(uint64_t seed) {
    batch_ =
        ValueOrThrow(envsim::EnvironmentBatch::Make(name_, {.num_envs = n_, .first_seed = seed}));
  }

  std::string name_;
  int n_;
  std::unique_ptr<envsim::EnvironmentBatch> batch_;
};

// A scripted expert as a callable: expert(obs) -> action.
class PyExpert {
 public:
  PyExpert(const std::string& env, const std::string& name, float noise, float sluggish)
      : expert_(
            ValueOrThrow(envsim::MakeExpert(env, name, {.noise = noise, .sluggish = sluggish}))),
        spec_(ValueOrThrow(envsim::EnvironmentSpecFor(env))) {}

  void Reset(uint64_t seed) { expert_->Reset(seed); }

  pyb::array_t<float> Act(const pyb::handle& obs) {
    pyb::array_t<float> o = ToFloatArray(obs, {spec_.obs_dim}, "obs");
    std::vector<float> action(static_cast<size_t>(spec_.action_dim));
    {
      pyb::gil_scoped_release nogil;
      expert_->Act(std::span<const float>(o.data(), static_cast<size_t>(o.size())), action);
    }
    return NewArray(action.data(), {spec_.action_dim});
  }

 private:
  std::unique_ptr<envsim::Expert> expert_;
  EnvironmentSpec spec_;
};

}  // namespace

void RegisterEnvironments(pyb::module_& m) {
  pyb::class_<PyEnv>(m, "Env", "One registered environment (not thread-safe: one owner).")
      .def(pyb::init<const std::string&>(), pyb::arg("name"))
      .def_property_readonly("spec", [](const PyEnv& e) { return SpecDict(e.spec()); })
      .def("reset", &PyEnv::Reset, pyb::arg("seed"))
      .def("step", &PyEnv::Step, pyb::arg("action"))
      .def("render", &PyEnv::Render)
      .def_property_readonly("episode_step", &PyEnv::episode_step)
      .def_property_readonly("episode_return", &PyEnv::episode_return)
      .def_property_readonly("seed", &PyEnv::seed);
  pyb::class_<PyVecEnv>(m, "VecEnv", "n environments stepped in one call (not thread-safe).")
      .def(pyb::init<std::string, int>(), pyb::arg("name"), pyb::arg("n"))
      .def_property_readonly("spec", [](const PyVecEnv& e) { return SpecDict(e.spec()); })
      .def_property_readonly("num_envs", &PyVecEnv::size)
      .def("reset", &PyVecEnv::Reset, pyb::arg("seed"))
      .def("step", &PyVecEnv::Step, pyb::arg("actions"));
  pyb::class_<PyExpert>(m, "Expert", "A scripted expert: expert(obs) -> action (one owner).")
      .def(pyb::init<const std::string&, const std::string&, float, float>(), pyb::arg("env"),
           pyb::arg("name") = "heuristic", pyb::arg("noise") = 0.0f, pyb::arg("sluggish") = 0.0f)
      .def("reset", &PyExpert::Reset, pyb::arg("seed"))
      .def("__call__", &PyExpert::Act, pyb::arg("obs"));
  m.def(
      "spec_of",
      [](const std::string& name) {
        return SpecDict(ValueOrThrow(envsim::EnvironmentSpecFor(name)));
      },
      pyb::arg("name"), "The spec of a registered or external environment name.");
  m.def(
      "external_env_name",
      [](const std::string& label, int obs_dim, int action_dim, const std::vector<float>& low,
         const std::vector<float>& high, int max_episode_steps) {
        return ValueOrThrow(
            envsim::ExternalEnvName(label, obs_dim, action_dim, low, high, max_episode_steps));
      },
      pyb::arg("label"), pyb::arg("obs_dim"), pyb::arg("action_dim"), pyb::arg("low"),
      pyb::arg("high"), pyb::arg("max_episode_steps"));
  m.def("list_envs", [] {
    std::vector<std::string> names;
    for (const EnvironmentSpec& s : envsim::ListEnvironments()) names.push_back(s.name);
    return names;
  });
}

}  // namespace col::py
