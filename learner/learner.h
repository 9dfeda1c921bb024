// Learner (Acme's name): the one learner role of col, used by col-train (in one
// process, over a LocalReplayClient) and col-learner (over DDS). It draws
// batches through a ReplayClient, takes the algorithm's gradient step, sends PER
// priorities back, offers its weights (pulled in process as a VariableSource,
// pushed every publish_every updates over DDS), and keeps the run's metrics:
// interval means of the losses, rates, evaluation rows and episodes.csv. What
// differs between the two processes is only the schedule around Step() (their
// composition roots) and the transport behind the clients.
// Not thread-safe: one owner thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idl/base/status.h"
#include "idl/core/environment_spec.h"
#include "idl/core/replay_client.h"
#include "idl/core/variable_client.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/demos.pb.h"
#include "learner/algorithm.h"
#include "learner/train/metrics.h"
#include "learner/train/progress.h"
#include "learner/train/train_config.h"

namespace col::learner {

struct LearnerOptions {
  // The run's env steps as the composition counts them (col-train: its actor's
  // steps; col-learner: the replay's agent inserts). Required.
  std::function<uint64_t()> env_steps;
  // Pushes a snapshot to the actors (col-learner: col/weights); empty: none
  // (in-process actors pull through VariableSource).
  std::function<Status(const WeightSnapshot&)> publish;
  int publish_every = 50;  // RL updates between pushed snapshots (with `publish`)
  // When set, a due snapshot waits (asked again after each update) until this
  // says the wire can take one: col-learner holds it while the previous one is
  // not yet acknowledged, so a lossy reader is not starved by replacements.
  std::function<bool()> publish_ready;
  // Longest one Step waits for a batch.
  std::chrono::milliseconds sample_timeout{0};
  // A Step without a batch is an error (col-train: the schedule only asks when
  // the replay can serve); otherwise Step returns Ok(false) and is asked again.
  bool batch_required = false;
  // A finished evaluation waits for the next metrics row (WriteRow or Finish)
  // instead of making a row of its own. For col-learner, whose evaluator reports
  // at any moment: every row then closes a log interval, as col-train's rows do
  // (its evaluation row is that interval's row), so the rates and loss means are
  // over comparable intervals rather than the few milliseconds since the last row.
  bool eval_with_next_row = false;
  // Every demonstration transition, for algorithms that use them all at once
  // (DAPG's augmented gradient); CoL samples its expert rows from the replay.
  Batch demonstrations;
};

// Every demonstration transition in one batch (obs and action only: what
// DAPG's augmented gradient uses each iteration, LearnerOptions.demonstrations).
Batch DemonstrationBatch(const std::vector<DemoEpisode>& demos, const EnvironmentSpec& spec);

class Learner : public VariableSource {
 public:
  // Builds the variant's algorithm (learner::Algorithm: DapgLearner from
  // `config.dapg` for variant dapg, else CoLLearner from `config.learner`)
  // seeded by `config.seed`.
  // `replay` outlives the learner. The run files are opened by OpenRunFiles.
  static Result<std::unique_ptr<Learner>> Create(const TrainConfig& config,
                                                 const EnvironmentSpec& spec, ReplayClient* replay,
                                                 LearnerOptions options);
  ~Learner() override;
  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;

  // Opens config.out/metrics.csv and episodes.csv (`append`: continue them).
  Status OpenRunFiles(bool append);

  // One update: one batch (all expert in pre-training), one gradient step,
  // |TD error| back to the replay for prioritized variants, a pushed snapshot
  // every publish_every RL updates. Ok(false): no batch within sample_timeout.
  // A non-finite loss poisons the learner (FailedPrecondition, logged): from then
  // on Step, Publish and MakeCheckpoint refuse, so a NaN network never reaches
  // the actors or overwrites a good checkpoint.
  // `stats`, when given, receives the update's statistics. `batch_size` > 0
  // overrides the algorithm's batch size for the phase (required when that is 0).
  Result<bool> Step(Phase phase, UpdateStats* stats = nullptr, int batch_size = 0);
  // One update on a batch the caller assembled (col-learner's DAPG iterations,
  // from OnPolicyEpisodes): Step without the sampling and without the pushed
  // snapshot (the caller publishes). Poisons on a non-finite loss as Step does.
  Status Train(const Batch& batch, Phase phase, UpdateStats* stats = nullptr);

  // The pre-training schedule, the same in every process: Steps until exactly
  // the configured pre-training updates are done (none when the pre-training
  // loss is kNone), a metrics row every log_every updates. `between` runs after
  // every Step (stats, progress); returns early, Ok, once `stopping()`.
  Status Pretrain(const std::function<bool()>& stopping, const std::function<Status()>& between);
  // Marks the start of the RL phase (rows and snapshots say "train" from now on).
  void StartRl() { in_pretrain_ = false; }
  bool in_pretrain() const { return in_pretrain_; }
  const char* phase_name() const { return in_pretrain_ ? "pretrain" : "train"; }

  // Pushes the current actor weights (version + 1) through options.publish.
  // Refuses (FailedPrecondition, and poisons the learner) weights that are not
  // finite.
  Status Publish();

  // An episode from any actor: written to episodes.csv; a training episode's
  // return goes into the next row's train_return_mean; evaluation episodes are
  // grouped by the learner step they evaluated and make one evaluation row when
  // eval_episodes of them arrived (with options.eval_with_next_row: fill the
  // next row; a second one finished before that row writes the first's). An
  // evaluation episode of the weights the algorithm has now gets the algorithm's
  // InitialValue of its first state (episodes.csv's initial_value).
  Status ObserveEpisode(const EpisodeSummary& episode);
  // A metrics row now (interval means since the last row), carrying the
  // evaluation waiting for it, if any.
  Status WriteRow();
  // The row at the end of a run, unless the last row already is at this point
  // and no evaluation waits for a row.
  Status Finish();

  // The learner's part of a checkpoint: algorithm state, env, env steps,
  // weights version, and in `run` the wall clock and last evaluation. The caller
  // adds its schedule's counters to `run` and writes the file.
  // FailedPrecondition when the learner is poisoned or the state is not finite.
  Result<LearnerCheckpoint> MakeCheckpoint() const;
  // Restores what MakeCheckpoint saved. All or nothing for the algorithm.
  Status Restore(const LearnerCheckpoint& checkpoint);

  // VariableSource: the in-process view, versioned by the learner step.
  uint64_t variables_version() const override { return algorithm_->learner_step(); }
  WeightSnapshot Variables() const override;

  ProgressState Progress(uint64_t env_steps_total) const;
  const Algorithm& algorithm() const { return *algorithm_; }
  uint64_t learner_step() const { return algorithm_->learner_step(); }
  uint64_t weights_version() const { return version_; }
  const UpdateStats& last_stats() const { return last_stats_; }
  // Why the learner stopped accepting work (a non-finite loss or weights), if it did.
  const std::optional<std::string>& poisoned() const { return poisoned_; }
  std::optional<double> last_eval() const { return last_eval_; }
  double wall_s() const;

 private:
  // Averages of the update statistics over one metrics interval.
  struct LossAverages {
    double q = 0, actor = 0, bc = 0, q_mean = 0;
    int n = 0;
    void Add(const UpdateStats& s);
    void FillAndReset(MetricsRow* row);
  };

  Learner(const TrainConfig& config, const EnvironmentSpec& spec, ReplayClient* replay,
          LearnerOptions options, std::unique_ptr<Algorithm> algorithm);

  const TrainConfig config_;
  const EnvironmentSpec spec_;
  ReplayClient* replay_;
  const LearnerOptions options_;
  std::unique_ptr<Algorithm> algorithm_;
  std::unique_ptr<RunWriter> writer_;
  Batch batch_;
  UpdateStats last_stats_;
  LossAverages losses_;
  std::vector<float> priorities_;
  bool in_pretrain_ = true;
  uint64_t version_ = 0;  // snapshots pushed
  uint64_t since_publish_ = 0;
  double train_return_sum_ = 0;
  int train_returns_ = 0;
  // One evaluation's episodes so far: returns, discounted returns and the
  // algorithm's estimates of them (those the episodes have).
  struct EvalEpisodes {
    std::vector<double> returns, discounted, values;
  };
  // A finished evaluation: what its metrics row carries.
  struct EvalResult {
    MeanStderr ret;
    std::optional<double> discounted, value;
  };
  std::map<uint64_t, EvalEpisodes> eval_episodes_;  // learner step -> its episodes
  std::optional<double> last_eval_;
  std::optional<EvalResult> pending_eval_;  // finished, waiting for the next row
  // Writes a metrics row now, carrying `eval` when given.
  Status WriteRowWith(std::optional<EvalResult> eval);
  // Human interventions and their steps in the episodes observed (metrics.csv).
  uint64_t interventions_ = 0, intervention_steps_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double wall_offset_ = 0;  // wall seconds of the run before a resume
  // The last row: where the rates of the next one start.
  std::chrono::steady_clock::time_point row_t0_ = std::chrono::steady_clock::now();
  uint64_t row_env_steps_ = 0, row_updates_ = 0;
  bool row_written_ = false;
  std::optional<std::string> poisoned_;  // set once, by Poison
  // Records `why` (logged once) and returns it as FailedPrecondition.
  Status Poison(std::string why);
};

}  // namespace col::learner
