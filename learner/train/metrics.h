// The run folder's CSV outputs, shared by col-train and col-learner so both write
// the same files: metrics.csv (one row per log interval) and episodes.csv (every
// training and evaluation episode). Not thread-safe: one owner.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idl/base/status.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/transitions.pb.h"

namespace col::learner {

// One metrics.csv row. Optional fields print as empty cells.
struct MetricsRow {
  uint64_t env_steps = 0;
  uint64_t updates = 0;
  std::string phase;  // "pretrain" or "train"
  double wall_s = 0.0;
  std::optional<double> train_return_mean;  // training episodes since the last row
  std::optional<double> eval_return_mean;   // the evaluation made at this row, if any
  std::optional<double> eval_return_stderr;
  // The evaluation's mean discounted return (the learner's gamma) and the mean of
  // the learner's estimate of it at the episodes' first states (CoL: Q(s0, pi(s0)));
  // their gap is the critic's over- or under-estimation.
  std::optional<double> eval_discounted_return;
  std::optional<double> eval_initial_value;
  float loss_q = 0.0f;
  float loss_actor = 0.0f;
  float loss_bc = 0.0f;
  float q_mean = 0.0f;
  double updates_per_s = 0.0;
  double env_steps_per_s = 0.0;
  // Human interventions (runs of pilot-driven steps) and their steps in the
  // episodes reported so far, since the run started.
  uint64_t interventions = 0;
  uint64_t intervention_steps = 0;
};

class CsvFile {
 public:
  // Opens `path` for writing (or appending, when `append` and the file exists, in
  // which case the header is not written again; a file whose first line is not
  // `header`, written by another col version, is FailedPrecondition naming it).
  static Result<std::unique_ptr<CsvFile>> Open(const std::string& path, const std::string& header,
                                               bool append);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;

  // Writes one line (a newline is appended) and flushes, so a crash loses no row.
  Status WriteLine(const std::string& line);

 private:
  explicit CsvFile(std::FILE* f, std::string path) : f_(f), path_(std::move(path)) {}
  std::FILE* f_;
  std::string path_;
};

class RunWriter {
 public:
  // Opens DIR/metrics.csv and DIR/episodes.csv; `resume` appends to existing files.
  static Result<std::unique_ptr<RunWriter>> Open(const std::string& dir, bool resume);

  Status WriteMetrics(const MetricsRow& row);
  Status WriteEpisode(const EpisodeSummary& e);

  static const char* kMetricsHeader;
  static const char* kEpisodesHeader;

 private:
  RunWriter() = default;
  std::unique_ptr<CsvFile> metrics_;
  std::unique_ptr<CsvFile> episodes_;
};

// Mean and standard error of the mean (0 for fewer than two values).
struct MeanStderr {
  double mean = 0.0;
  double stderr_of_mean = 0.0;
};
MeanStderr ComputeMeanStderr(const std::vector<double>& values);

// Learner checkpoint files: a checksummed envelope (idl/checkpoint_file.h) of
// format "col.learner.v1" around a LearnerCheckpoint. Writing refuses
// (FailedPrecondition, the file untouched) a checkpoint whose networks or Adam
// moments are not finite.
inline constexpr char kLearnerCheckpointFormat[] = "col.learner.v1";
Status WriteLearnerCheckpoint(const std::string& path, const LearnerCheckpoint& checkpoint);
// NotFound, DataLoss (truncated, corrupt, wrong format) naming the file.
Result<LearnerCheckpoint> ReadLearnerCheckpoint(const std::string& path);

}  // namespace col::learner
