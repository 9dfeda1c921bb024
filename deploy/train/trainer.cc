#include "deploy/train/trainer.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>

#include "actors/actor.h"
#include "actors/adder.h"
#include "actors/environment_loop.h"
#include "actors/noise_factory.h"
#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "idl/base/main_runner.h"
#include "idl/core/variable_client.h"
#include "learner/learner.h"
#include "learner/train/metrics.h"
#include "learner/train/progress.h"
#include "replay/checkpoint.h"
#include "replay/client/local_replay_client.h"
#include "replay/table.h"

namespace col::train {
namespace {

using learner::Phase;
using learner::TrainConfig;

// The algorithm's discount: the episodes' discounted returns are what its
// value estimates estimate.
double Discount(const TrainConfig& c) {
  return learner::IsDapg(c) ? c.dapg.gamma : static_cast<double>(c.learner.gamma);
}

// Everything one training run owns, in construction order.
class Run {
 public:
  Run(const TrainConfig& c, const std::atomic<bool>* stop) : c_(c), stop_(stop) {}

  Status Setup(const std::string& config_text);
  Status Execute();

 private:
  bool Stopping() const { return stop_ != nullptr && stop_->load(); }
  std::string CheckpointDir() const { return c_.out + "/checkpoints"; }
  Status TrainRl();
  Status TrainOnPolicy();
  Status EndOfCycle();
  Status Evaluate();
  Status Checkpoint();
  Status Restore();
  void Progress(bool force);
  // The first error an episode callback met (they cannot return one).
  Status TakeEpisodeError() { return std::exchange(episode_error_, Status::Ok()); }

  const TrainConfig& c_;
  const std::atomic<bool>* stop_;
  EnvironmentSpec spec_;
  std::unique_ptr<replay::ReplayTable> table_;
  std::unique_ptr<replay::LocalReplayClient> replay_;
  std::unique_ptr<learner::Learner> learner_;
  std::optional<LocalVariableClient> variables_;
  std::unique_ptr<actors::ChunkAdder> adder_;
  std::unique_ptr<actors::Actor> actor_;
  std::unique_ptr<actors::EnvironmentLoop> loop_;
  std::unique_ptr<actors::EnvironmentLoop> eval_loop_;
  std::unique_ptr<learner::ProgressLine> progress_;
  Status episode_error_;
  double update_fraction_ = 0;  // carried fractional updates per env step
  uint64_t checkpoints_ = 0;
  uint64_t train_episodes_ = 0;      // training episodes finished (DAPG's iterations count them)
  bool pretrain_evaluated_ = false;  // the evaluation right after pre-training is done
  uint64_t last_log_steps_ = 0, last_eval_steps_ = 0, last_ckpt_steps_ = 0;
};

Status Run::Setup(const std::string& config_text) {
  COL_ASSIGN_OR_RETURN(auto probe, FlagValueError(envsim::MakeEnvironment(c_.env)));
  spec_ = probe->spec();

  std::vector<DemoEpisode> demos;
  if (!c_.demos.empty()) {
    COL_ASSIGN_OR_RETURN(envsim::DemoFile file, envsim::ReadDemoFile(c_.demos, &spec_));
    if (!file.warning.empty()) spdlog::warn("{}", file.warning);
    demos = std::move(file.episodes);
  }
  if (learner::UsesDemonstrations(c_) && demos.empty()) {
    return InvalidArgument(fmt::format(
        "variant '{}' trains on demonstrations ({}) but no demos file was given: pass --demos FILE "
        "(record one with col-env record)",
        c_.learner.variant,
        learner::IsDapg(c_)
            ? fmt::format("dapg_bc_epochs {}, dapg_lambda0 {}", c_.dapg.bc_epochs, c_.dapg.lambda0)
            : fmt::format("pretrain_steps {}, expert_fraction {}", c_.learner.pretrain_steps,
                          c_.learner.expert_fraction)));
  }

  replay::ReplayTableConfig rc;
  rc.agent_capacity = c_.agent_capacity;
  rc.selector.name = learner::ReplaySelectorFor(c_);
  rc.selector.fixed_ratio.expert_fraction = c_.learner.expert_fraction;
  rc.selector.prioritized.alpha = c_.per_alpha;
  rc.selector.prioritized.beta = c_.per_beta;
  rc.selector.prioritized.beta_final = c_.per_beta;
  rc.selector.prioritized.epsilon = c_.per_epsilon;
  // On-policy (DAPG): an iteration's batch is exactly the transitions it
  // stepped, however few, so no minimum fill.
  rc.rate_limiter =
      replay::RateLimiterConfig::MinSize(learner::IsDapg(c_) ? 1 : c_.min_replay_size);
  rc.seed = c_.seed * 7919 + 1;
  COL_ASSIGN_OR_RETURN(table_, replay::ReplayTable::Create(spec_.ToProto(), rc));
  if (!demos.empty()) {
    COL_RETURN_IF_ERROR(table_->InsertDemoEpisodes(demos).WithContext(c_.demos));
  }
  replay_ = std::make_unique<replay::LocalReplayClient>(table_.get());

  learner::LearnerOptions lo;
  lo.env_steps = [this] { return loop_->env_steps(); };
  lo.batch_required = true;  // the schedule asks only when the table can serve
  if (learner::IsDapg(c_)) lo.demonstrations = learner::DemonstrationBatch(demos, spec_);
  COL_ASSIGN_OR_RETURN(learner_, learner::Learner::Create(c_, spec_, replay_.get(), lo));

  std::error_code ec;
  std::filesystem::create_directories(CheckpointDir(), ec);
  if (ec) return Unavailable(fmt::format("cannot create {}: {}", CheckpointDir(), ec.message()));
  {
    std::ofstream f(c_.out + "/config.toml");
    f << config_text;
    if (!f) return Unavailable("cannot write " + c_.out + "/config.toml");
  }

  // One actor: num_envs training environments with noise, one evaluation
  // environment, both loops acting with the same policy.
  std::vector<std::unique_ptr<envsim::Environment>> envs;
  for (int i = 0; i < c_.num_envs; ++i) {
    COL_ASSIGN_OR_RETURN(auto env, envsim::MakeEnvironment(c_.env));
    envs.push_back(std::move(env));
  }
  adder_ = std::make_unique<actors::ChunkAdder>(
      0, spec_, c_.num_envs, actors::AdderConfig{},
      [this](TransitionChunk&& chunk) { return replay_->Insert(chunk); });
  variables_.emplace(learner_.get());
  actor_ = std::make_unique<actors::Actor>(&*variables_, adder_.get());
  auto on_episode = [this](const EpisodeSummary& e) {
    if (!e.evaluation()) ++train_episodes_;
    Status s = learner_->ObserveEpisode(e);
    if (!s.ok() && episode_error_.ok()) episode_error_ = s;
  };
  const actors::NoiseConfig noise{
      .kind = c_.noise, .sigma = c_.noise_sigma, .ou_theta = c_.ou_theta};
  loop_ = std::make_unique<actors::EnvironmentLoop>(
      std::move(envs), actor_.get(),
      actors::LoopConfig{.actor_id = 0, .seed = c_.seed, .noise = noise, .discount = Discount(c_)},
      on_episode);
  std::vector<std::unique_ptr<envsim::Environment>> eval_envs;
  eval_envs.push_back(std::move(probe));
  // A named config, noise "none" said: GCC 12's -Wmaybe-uninitialized misfires on
  // the defaulted std::string of a designated-initializer temporary (portable build).
  actors::LoopConfig eval_config;
  eval_config.actor_id = 1000000;
  eval_config.seed = c_.seed;
  eval_config.noise.kind = "none";
  eval_config.discount = Discount(c_);
  eval_loop_ = std::make_unique<actors::EnvironmentLoop>(std::move(eval_envs), actor_.get(),
                                                         eval_config, on_episode);

  const bool have_checkpoint = std::filesystem::exists(CheckpointDir() + "/learner.ckpt", ec);
  if (c_.resume && have_checkpoint) {
    COL_RETURN_IF_ERROR(Restore());
  } else if (c_.resume) {
    spdlog::warn("--resume: no checkpoint in {}, starting a new run", CheckpointDir());
  }
  COL_RETURN_IF_ERROR(learner_->OpenRunFiles(c_.resume && have_checkpoint));
  progress_ =
      std::make_unique<learner::ProgressLine>(c_.progress_seconds, isatty(STDERR_FILENO) != 0,
                                              loop_->env_steps(), learner_->learner_step());
  return Status::Ok();
}

// The deterministic policy of the learner's current weights on the fixed
// evaluation seeds; the learner writes the row when the last episode is in.
Status Run::Evaluate() {
  COL_RETURN_IF_ERROR(actor_->Update().status());
  std::vector<uint64_t> seeds;
  for (int i = 0; i < c_.eval_episodes; ++i) seeds.push_back(c_.eval_seed + i);
  eval_loop_->Evaluate(seeds);
  return TakeEpisodeError();
}

void Run::Progress(bool force) {
  progress_->Update(learner_->Progress(static_cast<uint64_t>(c_.env_steps)), force);
}

Status Run::TrainRl() {
  const uint64_t total = static_cast<uint64_t>(c_.env_steps);
  const bool learns = c_.learner.train_loss != learner::PhaseLoss::kNone;
  while (loop_->env_steps() < total) {
    if (Stopping()) return Checkpoint();
    COL_RETURN_IF_ERROR(actor_->Update().status());
    const uint64_t before = loop_->env_steps();
    while (loop_->env_steps() - before < static_cast<uint64_t>(c_.env_steps_per_cycle) &&
           loop_->env_steps() < total) {
      COL_RETURN_IF_ERROR(loop_->StepAll());
    }
    COL_RETURN_IF_ERROR(TakeEpisodeError());
    const uint64_t stepped = loop_->env_steps() - before;
    if (learns && table_->Sizes().agent >= c_.min_replay_size) {
      update_fraction_ += c_.learner.updates_per_env_step * static_cast<double>(stepped);
      while (update_fraction_ >= 1.0) {
        COL_RETURN_IF_ERROR(learner_->Step(Phase::kTrain).status());
        update_fraction_ -= 1.0;
      }
    }
    COL_RETURN_IF_ERROR(EndOfCycle());
  }
  return Status::Ok();
}

// DAPG's on-policy schedule: N complete episodes with the current Gaussian
// policy, then one iteration on exactly those transitions, in order, through
// the replay's queue selector (every transition handed out once). The last
// iteration finishes its episodes even past env_steps.
Status Run::TrainOnPolicy() {
  const uint64_t total = static_cast<uint64_t>(c_.env_steps);
  const auto n = static_cast<uint64_t>(c_.dapg.trajectories_per_iteration);
  while (loop_->env_steps() < total) {
    if (Stopping()) return Checkpoint();
    COL_RETURN_IF_ERROR(actor_->Update().status());
    const uint64_t before = loop_->env_steps();
    const uint64_t episodes_end = train_episodes_ + n;
    while (train_episodes_ < episodes_end) COL_RETURN_IF_ERROR(loop_->StepAll());
    COL_RETURN_IF_ERROR(TakeEpisodeError());
    COL_RETURN_IF_ERROR(actor_->Flush());
    const uint64_t stepped = loop_->env_steps() - before;
    COL_RETURN_IF_ERROR(learner_->Step(Phase::kTrain, nullptr, static_cast<int>(stepped))
                            .status()
                            .WithContext(fmt::format(
                                "DAPG iteration of {} transitions (agent_capacity {} must hold "
                                "them all)",
                                stepped, c_.agent_capacity)));
    COL_RETURN_IF_ERROR(EndOfCycle());
  }
  return Status::Ok();
}

// After a cycle's updates: the evaluation or metrics row, checkpoint and
// progress line that env_steps have come to.
Status Run::EndOfCycle() {
  const uint64_t steps = loop_->env_steps();
  if (c_.eval_every > 0 && steps - last_eval_steps_ >= static_cast<uint64_t>(c_.eval_every)) {
    last_eval_steps_ = steps - steps % static_cast<uint64_t>(c_.eval_every);
    last_log_steps_ = steps;
    COL_RETURN_IF_ERROR(Evaluate());
  } else if (c_.log_every > 0 && steps - last_log_steps_ >= static_cast<uint64_t>(c_.log_every)) {
    last_log_steps_ = steps;
    COL_RETURN_IF_ERROR(learner_->WriteRow());
  }
  if (c_.checkpoint_every > 0 &&
      steps - last_ckpt_steps_ >= static_cast<uint64_t>(c_.checkpoint_every)) {
    COL_RETURN_IF_ERROR(Checkpoint());
  }
  Progress(false);
  return Status::Ok();
}

Status Run::Execute() {
  COL_RETURN_IF_ERROR(learner_->Pretrain([this] { return Stopping(); },
                                         [this] {
                                           Progress(false);
                                           return Status::Ok();
                                         }));
  if (Stopping()) {
    COL_RETURN_IF_ERROR(Checkpoint());
    return Cancelled("stopped during pre-training; checkpoint written");
  }
  if (!pretrain_evaluated_) {
    COL_RETURN_IF_ERROR(Evaluate());
    pretrain_evaluated_ = true;
    COL_RETURN_IF_ERROR(Checkpoint());
  }
  learner_->StartRl();
  COL_RETURN_IF_ERROR(learner::IsDapg(c_) ? TrainOnPolicy() : TrainRl());
  if (Stopping()) return Cancelled("stopped; checkpoint written, continue with --resume");
  if (c_.env_steps > 0 && loop_->env_steps() != last_eval_steps_) {
    last_eval_steps_ = loop_->env_steps();
    COL_RETURN_IF_ERROR(Evaluate());
  }
  COL_RETURN_IF_ERROR(learner_->Finish());
  // A run that ends where it just checkpointed must not checkpoint again: the
  // extra checkpoint would reseed the replay, and a run resumed from here would
  // no longer match one that never stopped.
  if (loop_->env_steps() != last_ckpt_steps_) COL_RETURN_IF_ERROR(Checkpoint());
  Progress(true);
  progress_->Finish();
  return Status::Ok();
}

// A checkpoint ends the running episodes (both in the run that writes it and in
// one that resumes from it, so resuming is bit-for-bit) and reseeds replay
// sampling from the checkpoint index.
Status Run::Checkpoint() {
  COL_RETURN_IF_ERROR(loop_->AbortEpisodes());
  // The learner's state first: a refused one (not finite) leaves both files as they were.
  COL_ASSIGN_OR_RETURN(LearnerCheckpoint ck, learner_->MakeCheckpoint());
  ++checkpoints_;
  table_->Seed(c_.seed * 1000003 + checkpoints_);
  const std::string dir = CheckpointDir();
  COL_RETURN_IF_ERROR(replay::SaveCheckpoint(*table_, dir + "/replay.ckpt"));
  RunCounters& run = *ck.mutable_run();
  run.set_episodes(loop_->episodes());
  run.set_chunks_sent(adder_->chunks_sent());
  run.set_checkpoints(checkpoints_);
  run.set_update_fraction(update_fraction_);
  run.set_last_eval_steps(last_eval_steps_);
  run.set_last_log_steps(last_log_steps_);
  run.set_replay_inserts_total(table_->Stats().inserts_total());
  run.set_pretrain_evaluated(pretrain_evaluated_);
  last_ckpt_steps_ = loop_->env_steps();
  COL_RETURN_IF_ERROR(learner::WriteLearnerCheckpoint(dir + "/learner.ckpt", ck));
  spdlog::info("checkpoint {} at env step {}, update {}", checkpoints_, loop_->env_steps(),
               learner_->learner_step());
  return Status::Ok();
}

Status Run::Restore() {
  const std::string dir = CheckpointDir();
  const std::string path = dir + "/learner.ckpt";
  COL_ASSIGN_OR_RETURN(LearnerCheckpoint ck, learner::ReadLearnerCheckpoint(path));
  COL_RETURN_IF_ERROR(spec_.CheckCompatible(ck.env()).WithContext(path));
  COL_RETURN_IF_ERROR(replay::RestoreCheckpoint(dir + "/replay.ckpt", table_.get()));
  const RunCounters& run = ck.run();
  if (run.replay_inserts_total() != table_->Stats().inserts_total()) {
    return DataLoss(fmt::format(
        "{}: replay.ckpt holds {} inserts but learner.ckpt expects {}: the two checkpoints are "
        "from different moments (a crash between their writes); delete {} to start over",
        dir, table_->Stats().inserts_total(), run.replay_inserts_total(), dir));
  }
  COL_RETURN_IF_ERROR(learner_->Restore(ck).WithContext(path));
  loop_->SetCounters(ck.env_steps(), run.episodes());
  adder_->set_next_sequence(run.chunks_sent());
  checkpoints_ = run.checkpoints();
  update_fraction_ = run.update_fraction();
  last_eval_steps_ = run.last_eval_steps();
  last_log_steps_ = run.last_log_steps();
  last_ckpt_steps_ = ck.env_steps();
  pretrain_evaluated_ = run.pretrain_evaluated();
  spdlog::info("resumed from {}: env step {}, update {}", dir, ck.env_steps(),
               learner_->learner_step());
  return Status::Ok();
}

}  // namespace

Status RunTraining(const TrainConfig& config, const std::string& resolved_config_text,
                   const std::atomic<bool>* stop) {
  COL_RETURN_IF_ERROR(learner::ValidateTrainConfig(config));
  COL_RETURN_IF_ERROR(actors::ValidateNoiseConfig(
      {.kind = config.noise, .sigma = config.noise_sigma, .ou_theta = config.ou_theta}));
  Run run(config, stop);
  COL_RETURN_IF_ERROR(run.Setup(resolved_config_text));
  return run.Execute();
}

}  // namespace col::train
