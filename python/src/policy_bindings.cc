// col._col.Policy: the actor network of a learner checkpoint behind the actors'
// own NetworkPolicy, so Python acts exactly as col-actor does. Not thread-safe:
// one owner; the GIL is released while the network runs.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "actors/network_policy.h"
#include "learner/train/metrics.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"

namespace col::py {
namespace {

class PyPolicy {
 public:
  // `path`: a run folder (its checkpoints/learner.ckpt) or a learner checkpoint file.
  static std::unique_ptr<PyPolicy> Load(const std::string& path) {
    std::string file = path;
    if (std::filesystem::is_directory(path)) {
      file = (std::filesystem::path(path) / "checkpoints" / "learner.ckpt").string();
    }
    if (!std::filesystem::exists(file)) {
      ThrowIfError(NotFound(file + ": no learner checkpoint (col-train and col-learner write one "
                                   "at the end of a run and every --checkpoint-every steps)"),
                   /*file=*/true);
    }
    Result<LearnerCheckpoint> ck = [&] {
      pyb::gil_scoped_release nogil;
      return learner::ReadLearnerCheckpoint(file);
    }();
    ThrowIfError(ck.status().WithContext(file), /*file=*/true);
    auto p = std::unique_ptr<PyPolicy>(new PyPolicy());
    p->spec_ = ValueOrThrow(EnvironmentSpec::FromProto(ck->env()));
    ThrowIfError(p->policy_.LoadWeights(ck->actor()).WithContext(file));
    p->learner_step_ = ck->actor().learner_step();
    p->path_ = file;
    return p;
  }

  // (obs_dim,) -> (action_dim,), or (B, obs_dim) -> (B, action_dim).
  pyb::array_t<float> Act(const pyb::handle& obs) {
    const pyb::array any = pyb::array::ensure(obs);
    const bool batched = any && any.ndim() == 2;
    const int od = spec_.obs_dim, ad = spec_.action_dim;
    pyb::array_t<float> o =
        batched ? ToFloatArray(obs, {-1, od}, "obs") : ToFloatArray(obs, {od}, "obs");
    const pyb::ssize_t rows = batched ? o.shape(0) : 1;
    std::vector<float> out(static_cast<size_t>(rows * ad));
    {
      pyb::gil_scoped_release nogil;
      for (pyb::ssize_t i = 0; i < rows; ++i) {
        policy_.Act(std::span<const float>(o.data() + i * od, static_cast<size_t>(od)),
                    std::span<float>(out.data() + i * ad, static_cast<size_t>(ad)));
      }
    }
    if (batched) return NewArray(out.data(), {rows, ad});
    return NewArray(out.data(), {ad});
  }

  const EnvironmentSpec& spec() const { return spec_; }
  uint64_t learner_step() const { return learner_step_; }
  uint64_t version() const { return policy_.version(); }
  const std::string& path() const { return path_; }

 private:
  PyPolicy() = default;
  actors::NetworkPolicy policy_;
  EnvironmentSpec spec_;
  uint64_t learner_step_ = 0;
  std::string path_;
};

}  // namespace

void RegisterPolicy(pyb::module_& m) {
  pyb::class_<PyPolicy>(m, "Policy",
                        "A trained actor network from a learner checkpoint (one owner).")
      .def_static("load", &PyPolicy::Load, pyb::arg("run_dir_or_checkpoint"))
      .def("act", &PyPolicy::Act, pyb::arg("obs"))
      .def("__call__", &PyPolicy::Act, pyb::arg("obs"))
      .def_property_readonly("spec", [](const PyPolicy& p) { return SpecDict(p.spec()); })
      .def_property_readonly("learner_step", &PyPolicy::learner_step)
      .def_property_readonly("version", &PyPolicy::version)
      .def_property_readonly("path", &PyPolicy::path);
}

}  // namespace col::py
