#include "learner/train/metrics.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "envsim/environment.h"
#include "idl/checkpoint_file.h"
#include "learner/nn/finite.h"

namespace col::learner {

const char* RunWriter::kMetricsHeader =
    "env_steps,updates,phase,wall_s,train_return_mean,eval_return_mean,eval_return_stderr,"
    "loss_q,loss_actor,loss_bc,q_mean,updates_per_s,env_steps_per_s,interventions,"
    "intervention_steps,eval_discounted_return,eval_initial_value";
const char* RunWriter::kEpisodesHeader =
    "wall_time,actor_id,episode_id,evaluation,seed,return,length,end,policy_version,"
    "learner_step,actor_env_steps,discounted_return,initial_value";

MeanStderr ComputeMeanStderr(const std::vector<double>& values) {
  MeanStderr r;
  if (values.empty()) return r;
  const double n = static_cast<double>(values.size());
  for (double v : values) r.mean += v;
  r.mean /= n;
  if (values.size() < 2) return r;
  double sq = 0;
  for (double v : values) sq += (v - r.mean) * (v - r.mean);
  r.stderr_of_mean = std::sqrt(sq / (n - 1) / n);
  return r;
}

Status WriteLearnerCheckpoint(const std::string& path, const LearnerCheckpoint& checkpoint) {
  if (Status finite = nn::CheckFinite(checkpoint); !finite.ok()) {
    return FailedPrecondition(path + ": not written, the networks are not finite (" +
                              finite.message() + "); the file keeps the last good checkpoint");
  }
  return WriteCheckpointFile(path, kLearnerCheckpointFormat, checkpoint.SerializeAsString());
}

Result<LearnerCheckpoint> ReadLearnerCheckpoint(const std::string& path) {
  COL_ASSIGN_OR_RETURN(std::string payload, ReadCheckpointFile(path, kLearnerCheckpointFormat));
  LearnerCheckpoint checkpoint;
  if (!checkpoint.ParseFromString(payload)) return DataLoss(path + ": payload does not parse");
  return checkpoint;
}

Result<std::unique_ptr<CsvFile>> CsvFile::Open(const std::string& path, const std::string& header,
                                               bool append) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > 0;
  if (append && exists) {
    // Rows under another header would be read as the wrong columns.
    std::ifstream in(path);
    std::string first;
    std::getline(in, first);
    if (first != header) {
      return FailedPrecondition(fmt::format(
          "{} has other columns than this col writes (another version made it: its header is "
          "'{}'); continue that run with the col that started it, or start a new run folder",
          path, first));
    }
  }
  std::FILE* f = std::fopen(path.c_str(), append ? "a" : "w");
  if (f == nullptr) {
    return Unavailable(fmt::format("cannot open {} for writing: {}", path, std::strerror(errno)));
  }
  auto file = std::unique_ptr<CsvFile>(new CsvFile(f, path));
  if (!(append && exists)) COL_RETURN_IF_ERROR(file->WriteLine(header));
  return file;
}

CsvFile::~CsvFile() { std::fclose(f_); }

Status CsvFile::WriteLine(const std::string& line) {
  if (std::fputs(line.c_str(), f_) < 0 || std::fputc('\n', f_) < 0 || std::fflush(f_) != 0) {
    return Unavailable(fmt::format("write to {} failed: {}", path_, std::strerror(errno)));
  }
  return Status::Ok();
}

Result<std::unique_ptr<RunWriter>> RunWriter::Open(const std::string& dir, bool resume) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Unavailable(fmt::format("cannot create run folder {}: {}", dir, ec.message()));
  auto w = std::unique_ptr<RunWriter>(new RunWriter());
  COL_ASSIGN_OR_RETURN(w->metrics_, CsvFile::Open(dir + "/metrics.csv", kMetricsHeader, resume));
  COL_ASSIGN_OR_RETURN(w->episodes_, CsvFile::Open(dir + "/episodes.csv", kEpisodesHeader, resume));
  return w;
}

namespace {
std::string Opt(const std::optional<double>& v) {
  return v ? fmt::format("{:.4f}", *v) : std::string();
}
}  // namespace

Status RunWriter::WriteMetrics(const MetricsRow& r) {
  return metrics_->WriteLine(
      fmt::format("{},{},{},{:.3f},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.2f},{:.2f},{},{},{},{}",
                  r.env_steps, r.updates, r.phase, r.wall_s, Opt(r.train_return_mean),
                  Opt(r.eval_return_mean), Opt(r.eval_return_stderr), r.loss_q, r.loss_actor,
                  r.loss_bc, r.q_mean, r.updates_per_s, r.env_steps_per_s, r.interventions,
                  r.intervention_steps, Opt(r.eval_discounted_return), Opt(r.eval_initial_value)));
}

Status RunWriter::WriteEpisode(const EpisodeSummary& e) {
  return episodes_->WriteLine(fmt::format(
      "{:.3f},{},{},{},{},{:.4f},{},{},{},{},{},{},{}", e.wall_time(), e.actor_id(), e.episode_id(),
      e.evaluation() ? 1 : 0, e.seed(), e.episode_return(), e.length(),
      envsim::EndReasonName(e.end()), e.policy_version(), e.learner_step(), e.actor_env_steps(),
      Opt(e.has_discounted_return() ? std::optional(e.discounted_return()) : std::nullopt),
      Opt(e.has_initial_value() ? std::optional(e.initial_value()) : std::nullopt)));
}

}  // namespace col::learner
