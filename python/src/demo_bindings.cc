// col._col.read_demos / write_demos: demonstration files (envsim/demo_file.h)
// as numpy arrays per episode, validated by the C++ reader and writer
// themselves. Free functions; the GIL is released while files are read and
// written.
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"

namespace col::py {
namespace {

const char* SourceName(DemoSource s) {
  switch (s) {
    case DEMO_SOURCE_SCRIPTED:
      return "scripted";
    case DEMO_SOURCE_HUMAN:
      return "human";
    default:
      return "unspecified";
  }
}

EndReason EndReasonFromName(const std::string& name, const std::string& where) {
  for (int e = EndReason_MIN; e <= EndReason_MAX; ++e) {
    if (EndReason_IsValid(e) && name == envsim::EndReasonName(static_cast<EndReason>(e))) {
      return static_cast<EndReason>(e);
    }
  }
  throw pyb::value_error(where + ": end '" + name +
                         "' is not one of landed, crashed, out_of_bounds, time_limit, unstable, "
                         "aborted, unspecified");
}

pyb::array_t<bool> Bools(const google::protobuf::RepeatedField<bool>& v) {
  pyb::array_t<bool> a(v.size());
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

pyb::dict EpisodeDict(const DemoEpisode& e, const EnvSpec& spec) {
  const pyb::ssize_t t = e.num_steps();
  const pyb::ssize_t od = spec.obs_dim(), ad = spec.action_dim();
  pyb::dict d;
  d["seed"] = e.seed();
  d["obs"] = NewArray(e.obs().data(), {t, od});
  d["action"] = NewArray(e.action().data(), {t, ad});
  d["reward"] = NewArray(e.reward().data(), {t});
  d["next_obs"] = NewArray(e.next_obs().data(), {t, od});
  d["terminal"] = Bools(e.terminal());
  d["truncated"] = Bools(e.truncated());
  d["episode_return"] = e.episode_return();
  d["end"] = std::string(envsim::EndReasonName(e.end()));
  return d;
}

// Copies the array field `key` of episode `i` (shape (T,) + tail) into `out`.
// Returns T.
pyb::ssize_t Field(const pyb::dict& ep, const char* key, pyb::ssize_t steps,
                   std::vector<pyb::ssize_t> tail, const std::string& where,
                   google::protobuf::RepeatedField<float>* out) {
  if (!ep.contains(key)) throw pyb::value_error(where + ": missing field '" + key + "'");
  tail.insert(tail.begin(), steps);
  pyb::array_t<float> a = ToFloatArray(ep[key], tail, where + ": " + key);
  out->Add(a.data(), a.data() + a.size());
  return a.shape(0);
}

void Flags(const pyb::dict& ep, const char* key, pyb::ssize_t steps, const std::string& where,
           google::protobuf::RepeatedField<bool>* out) {
  if (!ep.contains(key)) throw pyb::value_error(where + ": missing field '" + key + "'");
  pyb::array a = pyb::array::ensure(ep[key]);
  if (!a || (a.dtype().kind() != 'b' && a.dtype().kind() != 'i' && a.dtype().kind() != 'u')) {
    throw pyb::type_error(where + ": " + key + ": expected booleans");
  }
  auto b = pyb::array_t<bool, pyb::array::c_style | pyb::array::forcecast>::ensure(a);
  if (b.ndim() != 1 || b.shape(0) != steps) {
    throw pyb::value_error(where + ": " + key + ": " + std::to_string(b.size()) +
                           " values, expected " + std::to_string(steps) + " (one per step)");
  }
  out->Add(b.data(), b.data() + b.size());
}

DemoEpisode EpisodeFrom(const pyb::handle& item, const EnvironmentSpec& spec, size_t i) {
  const std::string where = "episode " + std::to_string(i);
  if (!pyb::isinstance<pyb::dict>(item)) throw pyb::type_error(where + ": expected a dict");
  const pyb::dict ep = pyb::reinterpret_borrow<pyb::dict>(item);
  DemoEpisode e;
  const pyb::ssize_t t = Field(ep, "obs", -1, {spec.obs_dim}, where, e.mutable_obs());
  e.set_num_steps(static_cast<uint32_t>(t));
  Field(ep, "action", t, {spec.action_dim}, where, e.mutable_action());
  Field(ep, "reward", t, {}, where, e.mutable_reward());
  Field(ep, "next_obs", t, {spec.obs_dim}, where, e.mutable_next_obs());
  Flags(ep, "terminal", t, where, e.mutable_terminal());
  Flags(ep, "truncated", t, where, e.mutable_truncated());
  e.set_seed(ep.contains("seed") ? ep["seed"].cast<uint64_t>() : 0);
  double ret = 0;
  for (float r : e.reward()) ret += r;
  e.set_episode_return(ep.contains("episode_return") ? ep["episode_return"].cast<double>() : ret);
  EndReason end = END_UNSPECIFIED;
  if (ep.contains("end")) {
    end = EndReasonFromName(ep["end"].cast<std::string>(), where);
  } else if (t > 0 && e.truncated(static_cast<int>(t - 1))) {
    end = END_TIME_LIMIT;
  }
  e.set_end(end);
  return e;
}

pyb::object ReadDemos(const std::string& path) {
  envsim::DemoFile file;
  {
    pyb::gil_scoped_release nogil;
    Result<envsim::DemoFile> r = envsim::ReadDemoFile(path);
    if (r.ok())
      file = std::move(r).value();
    else {
      pyb::gil_scoped_acquire gil;
      ThrowIfError(r.status(), /*file=*/true);
    }
  }
  pyb::list episodes;
  for (const DemoEpisode& e : file.episodes) episodes.append(EpisodeDict(e, file.header.env()));
  pyb::dict header;
  const EnvironmentSpec spec = ValueOrThrow(EnvironmentSpec::FromProto(file.header.env()));
  header["env"] = SpecDict(spec);
  header["source"] = std::string(SourceName(file.header.source()));
  header["expert"] = file.header.expert();
  header["expert_noise"] = file.header.expert_noise();
  header["expert_sluggish"] = file.header.expert_sluggish();
  header["seeds"] = std::vector<uint64_t>(file.header.seeds().begin(), file.header.seeds().end());
  header["col_version"] = file.header.col_version();
  header["created_time"] = file.header.created_time();
  header["num_episodes"] = file.header.num_episodes();
  header["note"] = file.header.note();
  header["input_device"] = file.header.input_device();
  return pyb::make_tuple(episodes, header, file.truncated, file.warning);
}

void WriteDemos(const std::string& path, const pyb::sequence& episodes, const std::string& env,
                const std::string& source, const std::string& expert, const std::string& note) {
  const EnvironmentSpec spec = ValueOrThrow(envsim::EnvironmentSpecFor(env));
  std::vector<DemoEpisode> eps;
  for (size_t i = 0; i < episodes.size(); ++i) eps.push_back(EpisodeFrom(episodes[i], spec, i));
  DemoFileHeader header;
  *header.mutable_env() = spec.ToProto();
  if (source == "scripted") {
    header.set_source(DEMO_SOURCE_SCRIPTED);
  } else if (source == "human") {
    header.set_source(DEMO_SOURCE_HUMAN);
  } else if (source != "unspecified") {
    throw pyb::value_error("source '" + source + "': expected scripted, human or unspecified");
  }
  header.set_expert(expert);
  header.set_note(note);
  for (const DemoEpisode& e : eps) header.add_seeds(e.seed());
  Status s;
  {
    pyb::gil_scoped_release nogil;
    s = envsim::WriteDemoFile(path, header, eps);
  }
  ThrowIfError(s.WithContext(path), /*file=*/true);
}

}  // namespace

void RegisterDemos(pyb::module_& m) {
  m.def("read_demos", &ReadDemos, pyb::arg("path"),
        "(episodes, header, truncated, warning) of a demonstration file");
  m.def("write_demos", &WriteDemos, pyb::arg("path"), pyb::arg("episodes"), pyb::arg("env"),
        pyb::arg("source") = "scripted", pyb::arg("expert") = "", pyb::arg("note") = "");
}

}  // namespace col::py
