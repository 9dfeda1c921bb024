// col._col.RemoteActor: col-actor's own process body (actors::RunActor: the
// Actor, EnvironmentLoop, ChunkAdder, DdsReplayClient, DdsVariableClient and
// credit pacer) stepping Python environments (PyEnvironment). One owner: run()
// blocks its calling thread with the GIL released; stop() may be called from
// any thread.
#include <pybind11/stl.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "actors/actor_service.h"
#include "envsim/environment.h"
#include "idl/base/log.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"
#include "python/src/py_environment.h"

namespace col::py {
namespace {

class PyRemoteActor {
 public:
  PyRemoteActor(pyb::list envs, std::string env_name, actors::ActorServiceConfig config,
                std::string log_level)
      : envs_(std::move(envs)), config_(std::move(config)), log_level_(std::move(log_level)) {
    config_.env = std::move(env_name);
    spec_ = ValueOrThrow(envsim::EnvironmentSpecFor(config_.env));
    if (envs_.empty()) throw pyb::value_error("RemoteActor: no environment given");
    config_.num_envs = static_cast<int>(envs_.size());
  }

  // Runs until col-launch's shutdown, stop(), max_env_steps or a failure of a
  // Python environment (re-raised here).
  void Run() {
    if (running_) throw pyb::value_error("RemoteActor.run: already running");
    // One pattern per process (spdlog's): the messages name the actor themselves. Before
    // the running flag, so a bad log level leaves the actor runnable.
    ThrowIfError(SetupLogging("col.RemoteActor", log_level_));
    if (running_.exchange(true)) throw pyb::value_error("RemoteActor.run: already running");
    stop_ = false;
    PyFailure failure(&stop_);
    size_t next = 0;
    actors::ActorServiceConfig c = config_;
    c.make_env = [&]() -> Result<std::unique_ptr<envsim::Environment>> {
      pyb::gil_scoped_acquire gil;
      pyb::object env = envs_[next % envs_.size()];
      ++next;
      return std::unique_ptr<envsim::Environment>(
          std::make_unique<PyEnvironment>(env, spec_, &failure));
    };
    Status s;
    {
      pyb::gil_scoped_release nogil;
      s = actors::RunActor(c, stop_);
    }
    running_ = false;
    if (std::exception_ptr e = failure.error()) std::rethrow_exception(e);
    ThrowIfError(s);
  }

  void Stop() { stop_ = true; }
  const std::string& env_name() const { return config_.env; }
  uint32_t actor_id() const { return config_.actor_id; }

 private:
  pyb::list envs_;
  actors::ActorServiceConfig config_;
  std::string log_level_;
  EnvironmentSpec spec_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
};

}  // namespace

void RegisterRemoteActor(pyb::module_& m) {
  pyb::class_<PyRemoteActor>(m, "RemoteActor",
                             "col-actor stepping Python environments (run() blocks; stop() from "
                             "any thread).")
      .def(pyb::init([](pyb::list envs, std::string env_name, uint32_t actor_id, uint64_t seed,
                        bool evaluator, int eval_episodes, uint64_t eval_seed,
                        uint64_t eval_every_updates, double eval_every_seconds, std::string noise,
                        float noise_sigma, int chunk_steps, bool pace_by_credit,
                        uint64_t max_env_steps, double stats_seconds, int dds_domain,
                        std::string dds_profile, std::string dds_profile_file,
                        std::vector<std::string> control_from, std::string log_level) {
             actors::ActorServiceConfig c;
             c.actor_id = actor_id;
             c.seed = seed;
             c.evaluator = evaluator;
             c.eval_episodes = eval_episodes;
             c.eval_seed = eval_seed;
             c.eval_every_updates = eval_every_updates;
             c.eval_every_seconds = eval_every_seconds;
             c.noise.kind = std::move(noise);
             c.noise.sigma = noise_sigma;
             if (chunk_steps < 1) throw pyb::value_error("chunk_steps: must be >= 1");
             c.adder.chunk_steps = chunk_steps;
             c.pace_by_credit = pace_by_credit;
             c.pilot_seat = false;  // a pilot needs a picture and a real-time rate
             c.max_env_steps = max_env_steps;
             c.stats_seconds = stats_seconds;
             c.dds.domain_id = dds_domain;
             c.dds.profile = std::move(dds_profile);
             c.dds.profile_file = std::move(dds_profile_file);
             c.dds.control_from = std::move(control_from);
             return std::make_unique<PyRemoteActor>(std::move(envs), std::move(env_name),
                                                    std::move(c), std::move(log_level));
           }),
           pyb::arg("envs"), pyb::arg("env_name"), pyb::arg("actor_id"), pyb::arg("seed"),
           pyb::arg("evaluator"), pyb::arg("eval_episodes"), pyb::arg("eval_seed"),
           pyb::arg("eval_every_updates"), pyb::arg("eval_every_seconds"), pyb::arg("noise"),
           pyb::arg("noise_sigma"), pyb::arg("chunk_steps"), pyb::arg("pace_by_credit"),
           pyb::arg("max_env_steps"), pyb::arg("stats_seconds"), pyb::arg("dds_domain"),
           pyb::arg("dds_profile"), pyb::arg("dds_profile_file"), pyb::arg("control_from"),
           pyb::arg("log_level"))
      .def("run", &PyRemoteActor::Run)
      .def("stop", &PyRemoteActor::Stop)
      .def_property_readonly("env_name", &PyRemoteActor::env_name)
      .def_property_readonly("actor_id", &PyRemoteActor::actor_id);
}

}  // namespace col::py
