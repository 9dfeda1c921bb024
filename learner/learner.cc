#include "learner/learner.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "idl/base/clock.h"
#include "learner/col/col_learner.h"
#include "learner/dapg/dapg_learner.h"
#include "learner/nn/finite.h"

namespace col::learner {

using Clock = std::chrono::steady_clock;

void Learner::LossAverages::Add(const UpdateStats& s) {
  q += s.loss_q;
  actor += s.loss_actor;
  bc += s.loss_bc;
  q_mean += s.q_mean;
  ++n;
}

void Learner::LossAverages::FillAndReset(MetricsRow* row) {
  if (n > 0) {
    row->loss_q = static_cast<float>(q / n);
    row->loss_actor = static_cast<float>(actor / n);
    row->loss_bc = static_cast<float>(bc / n);
    row->q_mean = static_cast<float>(q_mean / n);
  }
  *this = LossAverages();
}

Batch DemonstrationBatch(const std::vector<DemoEpisode>& demos, const EnvironmentSpec& spec) {
  int n = 0;
  for (const DemoEpisode& e : demos) n += static_cast<int>(e.num_steps());
  Batch b;
  b.Resize(n, spec.obs_dim, spec.action_dim);
  b.obs.clear();
  b.action.clear();
  for (const DemoEpisode& e : demos) {
    b.obs.insert(b.obs.end(), e.obs().begin(), e.obs().end());
    b.action.insert(b.action.end(), e.action().begin(), e.action().end());
  }
  return b;
}

Result<std::unique_ptr<Learner>> Learner::Create(const TrainConfig& config,
                                                 const EnvironmentSpec& spec, ReplayClient* replay,
                                                 LearnerOptions options) {
  COL_CHECK(replay != nullptr && options.env_steps);
  if (options.publish && options.publish_every < 1) {
    return InvalidArgument("publish_every: must be >= 1");
  }
  std::unique_ptr<Algorithm> algorithm;
  if (IsDapg(config)) {
    DapgConfig dc = config.dapg;
    dc.seed = config.seed;
    COL_ASSIGN_OR_RETURN(
        algorithm, DapgLearner::Create(dc, spec.obs_dim, spec.action_dim, options.demonstrations));
  } else {
    CoLConfig lc = config.learner;
    lc.seed = config.seed;
    COL_ASSIGN_OR_RETURN(algorithm, CoLLearner::Create(lc, spec.obs_dim, spec.action_dim));
  }
  return std::unique_ptr<Learner>(
      new Learner(config, spec, replay, std::move(options), std::move(algorithm)));
}

Learner::Learner(const TrainConfig& config, const EnvironmentSpec& spec, ReplayClient* replay,
                 LearnerOptions options, std::unique_ptr<Algorithm> algorithm)
    : config_(config),
      spec_(spec),
      replay_(replay),
      options_(std::move(options)),
      algorithm_(std::move(algorithm)) {}

Learner::~Learner() = default;

Status Learner::OpenRunFiles(bool append) {
  COL_ASSIGN_OR_RETURN(writer_, RunWriter::Open(config_.out, append));
  return Status::Ok();
}

Status Learner::Poison(std::string why) {
  if (!poisoned_) {
    poisoned_ = std::move(why);
    spdlog::error("learner stopped: {}", *poisoned_);
  }
  return FailedPrecondition(*poisoned_);
}

Result<bool> Learner::Step(Phase phase, UpdateStats* stats, int batch_size) {
  if (poisoned_) return FailedPrecondition(*poisoned_);
  if (batch_size <= 0) batch_size = algorithm_->batch_size(phase);
  COL_CHECK(batch_size > 0);
  const SampleSpec spec{.batch_size = batch_size,
                        .expert_only = phase == Phase::kPretrain,
                        .timeout = options_.sample_timeout};
  COL_ASSIGN_OR_RETURN(const bool got, replay_->Sample(spec, &batch_));
  if (!got) {
    if (!options_.batch_required) return false;
    return Unavailable(fmt::format("the replay could not serve a{} batch of {}",
                                   spec.expert_only ? "n expert-only" : "", spec.batch_size));
  }
  COL_RETURN_IF_ERROR(Train(batch_, phase, stats));
  if (phase == Phase::kTrain && options_.publish &&
      ++since_publish_ >= static_cast<uint64_t>(options_.publish_every) &&
      (!options_.publish_ready || options_.publish_ready())) {
    COL_RETURN_IF_ERROR(Publish());
  }
  return true;
}

Status Learner::Train(const Batch& batch, Phase phase, UpdateStats* stats) {
  if (poisoned_) return FailedPrecondition(*poisoned_);
  COL_RETURN_IF_ERROR(algorithm_->Update(batch, phase, &last_stats_));
  const UpdateStats& u = last_stats_;
  if (!std::isfinite(u.loss_q) || !std::isfinite(u.loss_actor) || !std::isfinite(u.loss_bc)) {
    return Poison(fmt::format(
        "update {} has a non-finite loss (q {}, actor {}, bc {}): no more updates, snapshots or "
        "checkpoints from this learner; the last checkpoint written stays as it was",
        algorithm_->learner_step(), u.loss_q, u.loss_actor, u.loss_bc));
  }
  if (stats != nullptr) *stats = last_stats_;
  losses_.Add(last_stats_);
  if (algorithm_->prioritized() && !last_stats_.td_error.empty()) {
    // |TD error| only: the replay's selector adds its epsilon and exponent.
    priorities_.resize(last_stats_.td_error.size());
    for (size_t i = 0; i < priorities_.size(); ++i) {
      priorities_[i] = std::fabs(last_stats_.td_error[i]);
    }
    COL_RETURN_IF_ERROR(replay_->UpdatePriorities(batch.item_id, priorities_));
  }
  return Status::Ok();
}

Status Learner::Pretrain(const std::function<bool()>& stopping,
                         const std::function<Status()>& between) {
  const uint64_t total = algorithm_->pretrain_steps_total();
  if (algorithm_->pretrain_steps_done() >= total) return Status::Ok();
  in_pretrain_ = true;
  spdlog::info("pre-training: {} updates on all-expert batches of {}", total,
               algorithm_->batch_size(Phase::kPretrain));
  while (algorithm_->pretrain_steps_done() < total) {
    if (stopping && stopping()) return Status::Ok();
    COL_ASSIGN_OR_RETURN(const bool stepped, Step(Phase::kPretrain));
    if (stepped && config_.log_every > 0 &&
        algorithm_->pretrain_steps_done() % static_cast<uint64_t>(config_.log_every) == 0) {
      COL_RETURN_IF_ERROR(WriteRow());
    }
    if (between) COL_RETURN_IF_ERROR(between());
  }
  return Status::Ok();
}

Status Learner::Publish() {
  if (poisoned_) return FailedPrecondition(*poisoned_);
  WeightSnapshot w = algorithm_->ActorSnapshot();
  if (Status finite = nn::CheckFinite(w); !finite.ok()) {
    return Poison(fmt::format("refusing to publish weights of update {}: {}",
                              algorithm_->learner_step(), finite.message()));
  }
  w.set_version(++version_);
  w.set_learner_step(algorithm_->learner_step());
  w.set_phase(phase_name());
  w.set_publish_time(UnixSeconds());
  since_publish_ = 0;
  return options_.publish(w);
}

WeightSnapshot Learner::Variables() const {
  WeightSnapshot w = algorithm_->ActorSnapshot();
  w.set_version(algorithm_->learner_step());
  return w;
}

Status Learner::ObserveEpisode(const EpisodeSummary& episode) {
  COL_CHECK(writer_ != nullptr);
  std::optional<EpisodeSummary> valued;
  if (episode.evaluation() && episode.initial_obs_size() > 0 &&
      episode.learner_step() == algorithm_->learner_step()) {
    const std::optional<double> v = algorithm_->InitialValue(
        {episode.initial_obs().data(), static_cast<size_t>(episode.initial_obs_size())});
    if (v) {
      valued = episode;
      valued->set_initial_value(*v);
    }
  }
  const EpisodeSummary& e = valued ? *valued : episode;
  COL_RETURN_IF_ERROR(writer_->WriteEpisode(e));
  interventions_ += e.interventions();
  intervention_steps_ += e.intervention_steps();
  if (!e.evaluation()) {
    train_return_sum_ += e.episode_return();
    ++train_returns_;
    return Status::Ok();
  }
  EvalEpisodes& group = eval_episodes_[e.learner_step()];
  group.returns.push_back(e.episode_return());
  if (e.has_discounted_return()) group.discounted.push_back(e.discounted_return());
  if (e.has_initial_value()) group.values.push_back(e.initial_value());
  if (static_cast<int>(group.returns.size()) < config_.eval_episodes) return Status::Ok();
  EvalResult result;
  result.ret = ComputeMeanStderr(group.returns);
  if (!group.discounted.empty()) result.discounted = ComputeMeanStderr(group.discounted).mean;
  if (!group.values.empty()) result.value = ComputeMeanStderr(group.values).mean;
  eval_episodes_.erase(e.learner_step());
  const MeanStderr& m = result.ret;
  last_eval_ = m.mean;
  spdlog::info(
      "evaluation of learner step {} at env step {}: mean return {:.1f} +- {:.1f} over {} "
      "episodes",
      e.learner_step(), options_.env_steps(), m.mean, m.stderr_of_mean, config_.eval_episodes);
  if (!options_.eval_with_next_row) return WriteRowWith(result);
  if (pending_eval_) COL_RETURN_IF_ERROR(WriteRow());
  pending_eval_ = result;
  return Status::Ok();
}

Status Learner::WriteRow() {
  std::optional<EvalResult> eval = std::move(pending_eval_);
  pending_eval_.reset();
  return WriteRowWith(std::move(eval));
}

Status Learner::WriteRowWith(std::optional<EvalResult> eval) {
  COL_CHECK(writer_ != nullptr);
  const auto now = Clock::now();
  MetricsRow row;
  row.env_steps = options_.env_steps();
  row.updates = algorithm_->learner_step();
  row.phase = phase_name();
  row.wall_s = wall_s();
  if (train_returns_ > 0) row.train_return_mean = train_return_sum_ / train_returns_;
  train_return_sum_ = 0;
  train_returns_ = 0;
  if (eval) {
    row.eval_return_mean = eval->ret.mean;
    row.eval_return_stderr = eval->ret.stderr_of_mean;
    row.eval_discounted_return = eval->discounted;
    row.eval_initial_value = eval->value;
  }
  losses_.FillAndReset(&row);
  row.interventions = interventions_;
  row.intervention_steps = intervention_steps_;
  const double dt = ToSeconds(now - row_t0_);
  if (dt > 0) {
    // As doubles: a replay restored to fewer inserts than the learner saw must
    // not wrap around to a rate of 1e19.
    row.updates_per_s = (static_cast<double>(row.updates) - static_cast<double>(row_updates_)) / dt;
    row.env_steps_per_s =
        (static_cast<double>(row.env_steps) - static_cast<double>(row_env_steps_)) / dt;
  }
  row_t0_ = now;
  row_updates_ = row.updates;
  row_env_steps_ = row.env_steps;
  row_written_ = true;
  return writer_->WriteMetrics(row);
}

Status Learner::Finish() {
  if (!pending_eval_ && row_written_ && row_env_steps_ == options_.env_steps() &&
      row_updates_ == algorithm_->learner_step()) {
    return Status::Ok();
  }
  return WriteRow();
}

Result<LearnerCheckpoint> Learner::MakeCheckpoint() const {
  if (poisoned_) return FailedPrecondition("not checkpointing: " + *poisoned_);
  LearnerCheckpoint ck;
  algorithm_->SaveCheckpoint(&ck);
  *ck.mutable_env() = spec_.ToProto();
  ck.set_env_steps(options_.env_steps());
  ck.set_weights_version(version_);
  RunCounters& run = *ck.mutable_run();
  run.set_wall_s(wall_s());
  if (last_eval_) run.set_last_eval(*last_eval_);
  run.set_interventions(interventions_);
  run.set_intervention_steps(intervention_steps_);
  if (Status finite = nn::CheckFinite(ck); !finite.ok()) {
    return FailedPrecondition(
        fmt::format("not checkpointing update {}: {}; the last checkpoint written stays as it was",
                    algorithm_->learner_step(), finite.message()));
  }
  return ck;
}

Status Learner::Restore(const LearnerCheckpoint& ck) {
  COL_RETURN_IF_ERROR(spec_.CheckCompatible(ck.env()));
  COL_RETURN_IF_ERROR(algorithm_->LoadCheckpoint(ck));
  version_ = ck.weights_version();
  wall_offset_ = ck.run().wall_s();
  if (ck.run().has_last_eval()) last_eval_ = ck.run().last_eval();
  interventions_ = ck.run().interventions();
  intervention_steps_ = ck.run().intervention_steps();
  row_env_steps_ = ck.env_steps();
  row_updates_ = algorithm_->learner_step();
  row_t0_ = Clock::now();
  row_written_ = true;  // the stopped run wrote its rows up to the checkpoint
  return Status::Ok();
}

ProgressState Learner::Progress(uint64_t env_steps_total) const {
  return MakeProgressState(phase_name(), options_.env_steps(), env_steps_total, *algorithm_,
                           last_eval_);
}

double Learner::wall_s() const { return wall_offset_ + ToSeconds(Clock::now() - start_); }

}  // namespace col::learner
