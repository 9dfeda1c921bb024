#include "learner/train/trainer.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "actors/adder.h"
#include "actors/environment_loop.h"
#include "actors/network_policy.h"
#include "actors/noise_factory.h"
#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "idl/base/clock.h"
#include "learner/col/col_learner.h"
#include "learner/train/metrics.h"
#include "learner/train/progress.h"
#include "replay/checkpoint.h"
#include "replay/table.h"

namespace col::learner {
namespace {

using Clock = std::chrono::steady_clock;

bool UsesDemonstrations(const CoLConfig& c) {
  return c.pretrain_steps > 0 || c.expert_fraction > 0.0;
}

// Averages of the update statistics over one log interval.
struct LossAverages {
  double q = 0, actor = 0, bc = 0, q_mean = 0;
  int n = 0;
  void Add(const UpdateStats& s) {
    q += s.loss_q;
    actor += s.loss_actor;
    bc += s.loss_bc;
    q_mean += s.q_mean;
    ++n;
  }
  void FillAndReset(MetricsRow* row) {
    if (n > 0) {
      row->loss_q = static_cast<float>(q / n);
      row->loss_actor = static_cast<float>(actor / n);
      row->loss_bc = static_cast<float>(bc / n);
      row->q_mean = static_cast<float>(q_mean / n);
    }
    *this = LossAverages();
  }
};

// Everything one training run owns.
class Run {
 public:
  Run(const TrainConfig& c, const std::atomic<bool>* stop) : c_(c), stop_(stop) {}

  Status Setup(const std::string& config_text);
  Status Execute();

 private:
  bool Stopping() const { return stop_ != nullptr && stop_->load(); }
  std::string CheckpointDir() const { return c_.out + "/checkpoints"; }
  Status Pretrain();
  Status TrainRl();
  Status UpdateOnce(Phase phase);
  Status Evaluate(const char* phase);
  Status WriteRow(const char* phase, std::optional<double> eval_mean,
                  std::optional<double> eval_stderr);
  Status Checkpoint();
  Status Restore();
  void Progress(const char* phase, bool force);

  const TrainConfig& c_;
  const std::atomic<bool>* stop_;
  envsim::EnvironmentSpec spec_;
  std::unique_ptr<replay::ReplayTable> table_;
  std::unique_ptr<CoLLearner> learner_;
  std::unique_ptr<RunWriter> writer_;
  actors::NetworkPolicy policy_;
  std::unique_ptr<actors::ChunkAdder> adder_;
  std::unique_ptr<actors::EnvironmentLoop> loop_;
  std::unique_ptr<actors::EnvironmentLoop> eval_loop_;
  std::unique_ptr<ProgressLine> progress_;
  replay::Batch batch_;
  LossAverages losses_;
  double train_return_sum_ = 0;
  int train_returns_ = 0;
  std::optional<double> last_eval_;
  double update_fraction_ = 0;  // carried fractional updates per env step
  uint64_t checkpoints_ = 0;
  bool pretrain_evaluated_ = false;  // the evaluation right after pre-training is done
  Clock::time_point start_ = Clock::now();
  double wall_offset_ = 0;  // wall seconds of the run before a resume
  uint64_t last_log_steps_ = 0, last_eval_steps_ = 0, last_ckpt_steps_ = 0;
  uint64_t rate_steps0_ = 0, rate_updates0_ = 0;
  Clock::time_point rate_t0_ = Clock::now();
};

Status Run::Setup(const std::string& config_text) {
  COL_ASSIGN_OR_RETURN(auto probe, envsim::MakeEnvironment(c_.env));
  spec_ = probe->spec();

  std::vector<DemoEpisode> demos;
  if (!c_.demos.empty()) {
    COL_ASSIGN_OR_RETURN(envsim::DemoFile file, envsim::ReadDemoFile(c_.demos, &spec_));
    if (file.truncated) spdlog::warn("{}", file.warning);
    demos = std::move(file.episodes);
  }
  if (UsesDemonstrations(c_.learner) && demos.empty()) {
    return InvalidArgument(fmt::format(
        "variant '{}' trains on demonstrations (pretrain_steps {}, expert_fraction {}) but no "
        "demos file was given: pass --demos FILE (record one with col-env record)",
        c_.learner.variant, c_.learner.pretrain_steps, c_.learner.expert_fraction));
  }

  replay::ReplayTableConfig rc;
  rc.agent_capacity = c_.agent_capacity;
  rc.selector.name = ReplaySelectorFor(c_);
  rc.selector.fixed_ratio.expert_fraction = c_.learner.expert_fraction;
  rc.selector.prioritized.alpha = c_.per_alpha;
  rc.selector.prioritized.beta = c_.per_beta;
  rc.selector.prioritized.beta_final = c_.per_beta;
  rc.selector.prioritized.epsilon = c_.per_epsilon;
  rc.rate_limiter = replay::RateLimiterConfig::MinSize(c_.min_replay_size);
  rc.seed = c_.seed * 7919 + 1;
  COL_ASSIGN_OR_RETURN(table_, replay::ReplayTable::Create(spec_.ToProto(), rc));
  if (!demos.empty()) {
    COL_RETURN_IF_ERROR(table_->InsertDemoEpisodes(demos).WithContext(c_.demos));
  }

  CoLConfig lc = c_.learner;
  lc.seed = c_.seed;
  COL_ASSIGN_OR_RETURN(learner_, CoLLearner::Create(lc, spec_.obs_dim, spec_.action_dim));

  std::error_code ec;
  std::filesystem::create_directories(CheckpointDir(), ec);
  if (ec) return Unavailable(fmt::format("cannot create {}: {}", CheckpointDir(), ec.message()));
  {
    std::ofstream f(c_.out + "/config.toml");
    f << config_text;
    if (!f) return Unavailable("cannot write " + c_.out + "/config.toml");
  }

  // Actors: num_envs training environments with noise, one evaluation environment.
  std::vector<std::unique_ptr<envsim::Environment>> envs;
  for (int i = 0; i < c_.num_envs; ++i) {
    COL_ASSIGN_OR_RETURN(auto env, envsim::MakeEnvironment(c_.env));
    envs.push_back(std::move(env));
  }
  adder_ = std::make_unique<actors::ChunkAdder>(
      0, spec_, c_.num_envs, actors::AdderConfig{},
      [this](TransitionChunk&& chunk) { return table_->InsertChunk(chunk); });
  auto on_episode = [this](const EpisodeSummary& e) {
    if (!e.evaluation()) {
      train_return_sum_ += e.episode_return();
      ++train_returns_;
    }
    Status s = writer_->WriteEpisode(e);
    if (!s.ok()) spdlog::error("{}", s.ToString());
  };
  const actors::NoiseConfig noise{
      .kind = c_.noise, .sigma = c_.noise_sigma, .ou_theta = c_.ou_theta};
  loop_ = std::make_unique<actors::EnvironmentLoop>(
      std::move(envs), &policy_, adder_.get(),
      actors::LoopConfig{.actor_id = 0, .seed = c_.seed, .noise = noise}, on_episode);
  std::vector<std::unique_ptr<envsim::Environment>> eval_envs;
  eval_envs.push_back(std::move(probe));
  eval_loop_ = std::make_unique<actors::EnvironmentLoop>(
      std::move(eval_envs), &policy_, nullptr,
      actors::LoopConfig{.actor_id = 1000000, .seed = c_.seed}, on_episode);

  const bool have_checkpoint = std::filesystem::exists(CheckpointDir() + "/learner.ckpt", ec);
  if (c_.resume && have_checkpoint) {
    COL_RETURN_IF_ERROR(Restore());
  } else if (c_.resume) {
    spdlog::warn("--resume: no checkpoint in {}, starting a new run", CheckpointDir());
  }
  COL_ASSIGN_OR_RETURN(writer_, RunWriter::Open(c_.out, c_.resume && have_checkpoint));
  progress_ = std::make_unique<ProgressLine>(c_.progress_seconds, isatty(STDERR_FILENO) != 0);
  return Status::Ok();
}

Status Run::UpdateOnce(Phase phase) {
  const bool expert_only = phase == Phase::kPretrain;
  COL_RETURN_IF_ERROR(table_->Sample(learner_->config().batch_size, expert_only,
                                     std::chrono::milliseconds(0), &batch_));
  UpdateStats stats;
  COL_RETURN_IF_ERROR(learner_->Update(batch_, phase, &stats));
  losses_.Add(stats);
  if (learner_->config().prioritized_replay && !stats.td_error.empty()) {
    std::vector<float> priorities(stats.td_error.size());
    for (size_t i = 0; i < priorities.size(); ++i) {
      priorities[i] = std::fabs(stats.td_error[i]) + c_.per_epsilon;
    }
    COL_RETURN_IF_ERROR(table_->UpdatePriorities(batch_.item_id, priorities));
  }
  return Status::Ok();
}

Status Run::Evaluate(const char* phase) {
  WeightSnapshot w = learner_->ActorSnapshot();
  w.set_version(learner_->learner_step());
  COL_RETURN_IF_ERROR(policy_.LoadWeights(w));
  std::vector<uint64_t> seeds;
  for (int i = 0; i < c_.eval_episodes; ++i) seeds.push_back(c_.eval_seed + i);
  eval_loop_->set_learner_step(learner_->learner_step());
  const auto episodes = eval_loop_->Evaluate(seeds);
  std::vector<double> returns;
  for (const auto& e : episodes) returns.push_back(e.episode_return());
  const MeanStderr m = ComputeMeanStderr(returns);
  last_eval_ = m.mean;
  spdlog::info(
      "evaluation at env step {} (update {}): mean return {:.1f} +- {:.1f} over {} "
      "episodes",
      loop_->env_steps(), learner_->learner_step(), m.mean, m.stderr_of_mean, episodes.size());
  return WriteRow(phase, m.mean, m.stderr_of_mean);
}

Status Run::WriteRow(const char* phase, std::optional<double> eval_mean,
                     std::optional<double> eval_stderr) {
  MetricsRow row;
  row.env_steps = loop_->env_steps();
  row.updates = learner_->learner_step();
  row.phase = phase;
  row.wall_s = wall_offset_ + ToSeconds(Clock::now() - start_);
  if (train_returns_ > 0) row.train_return_mean = train_return_sum_ / train_returns_;
  train_return_sum_ = 0;
  train_returns_ = 0;
  row.eval_return_mean = eval_mean;
  row.eval_return_stderr = eval_stderr;
  losses_.FillAndReset(&row);
  const double dt = ToSeconds(Clock::now() - rate_t0_);
  if (dt > 0) {
    row.updates_per_s = static_cast<double>(learner_->learner_step() - rate_updates0_) / dt;
    row.env_steps_per_s = static_cast<double>(loop_->env_steps() - rate_steps0_) / dt;
  }
  rate_t0_ = Clock::now();
  rate_updates0_ = learner_->learner_step();
  rate_steps0_ = loop_->env_steps();
  return writer_->WriteMetrics(row);
}

void Run::Progress(const char* phase, bool force) {
  progress_->Update(MakeProgressState(phase, loop_->env_steps(),
                                      static_cast<uint64_t>(c_.env_steps), *learner_, last_eval_),
                    force);
}

Status Run::Pretrain() {
  const uint64_t total = static_cast<uint64_t>(c_.learner.pretrain_steps);
  if (learner_->pretrain_steps_done() >= total || c_.learner.pretrain_loss == PhaseLoss::kNone) {
    return Status::Ok();
  }
  spdlog::info("pre-training: {} updates on all-expert batches of {}", total,
               c_.learner.batch_size);
  while (learner_->pretrain_steps_done() < total) {
    if (Stopping()) return Checkpoint();
    COL_RETURN_IF_ERROR(UpdateOnce(Phase::kPretrain));
    if (c_.log_every > 0 && learner_->pretrain_steps_done() % c_.log_every == 0) {
      COL_RETURN_IF_ERROR(WriteRow("pretrain", std::nullopt, std::nullopt));
    }
    Progress("pretrain", false);
  }
  return Status::Ok();
}

Status Run::TrainRl() {
  const uint64_t total = static_cast<uint64_t>(c_.env_steps);
  const bool learns = c_.learner.train_loss != PhaseLoss::kNone;
  while (loop_->env_steps() < total) {
    if (Stopping()) return Checkpoint();
    WeightSnapshot w = learner_->ActorSnapshot();
    w.set_version(learner_->learner_step());
    COL_RETURN_IF_ERROR(policy_.LoadWeights(w));
    loop_->set_learner_step(learner_->learner_step());
    const uint64_t before = loop_->env_steps();
    while (loop_->env_steps() - before < static_cast<uint64_t>(c_.env_steps_per_cycle) &&
           loop_->env_steps() < total) {
      COL_RETURN_IF_ERROR(loop_->StepAll());
    }
    const uint64_t stepped = loop_->env_steps() - before;
    if (learns && table_->Sizes().agent >= c_.min_replay_size) {
      update_fraction_ += c_.learner.updates_per_env_step * static_cast<double>(stepped);
      while (update_fraction_ >= 1.0) {
        COL_RETURN_IF_ERROR(UpdateOnce(Phase::kTrain));
        update_fraction_ -= 1.0;
      }
    }
    const uint64_t steps = loop_->env_steps();
    if (c_.eval_every > 0 && steps - last_eval_steps_ >= static_cast<uint64_t>(c_.eval_every)) {
      last_eval_steps_ = steps - steps % static_cast<uint64_t>(c_.eval_every);
      last_log_steps_ = steps;
      COL_RETURN_IF_ERROR(Evaluate("train"));
    } else if (c_.log_every > 0 && steps - last_log_steps_ >= static_cast<uint64_t>(c_.log_every)) {
      last_log_steps_ = steps;
      COL_RETURN_IF_ERROR(WriteRow("train", std::nullopt, std::nullopt));
    }
    if (c_.checkpoint_every > 0 &&
        steps - last_ckpt_steps_ >= static_cast<uint64_t>(c_.checkpoint_every)) {
      COL_RETURN_IF_ERROR(Checkpoint());
    }
    Progress("train", false);
  }
  return Status::Ok();
}

Status Run::Execute() {
  COL_RETURN_IF_ERROR(Pretrain());
  if (Stopping()) return Cancelled("stopped during pre-training; checkpoint written");
  if (!pretrain_evaluated_) {
    COL_RETURN_IF_ERROR(Evaluate("pretrain"));
    pretrain_evaluated_ = true;
    COL_RETURN_IF_ERROR(Checkpoint());
  }
  COL_RETURN_IF_ERROR(TrainRl());
  if (Stopping()) return Cancelled("stopped; checkpoint written, continue with --resume");
  if (c_.env_steps > 0 && loop_->env_steps() != last_eval_steps_) {
    last_eval_steps_ = loop_->env_steps();
    COL_RETURN_IF_ERROR(Evaluate("train"));
  }
  // A run that ends where it just checkpointed must not checkpoint again: the
  // extra checkpoint would reseed the replay, and a run resumed from here would
  // no longer match one that never stopped.
  if (loop_->env_steps() != last_ckpt_steps_) COL_RETURN_IF_ERROR(Checkpoint());
  Progress(c_.env_steps > 0 ? "train" : "pretrain", true);
  progress_->Finish();
  return Status::Ok();
}

// A checkpoint ends the running episodes (both in the run that writes it and in
// one that resumes from it, so resuming is bit-for-bit) and reseeds replay
// sampling from the checkpoint index.
Status Run::Checkpoint() {
  COL_RETURN_IF_ERROR(loop_->AbortEpisodes());
  ++checkpoints_;
  table_->Seed(c_.seed * 1000003 + checkpoints_);
  const std::string dir = CheckpointDir();
  COL_RETURN_IF_ERROR(replay::SaveCheckpoint(*table_, dir + "/replay.ckpt"));
  LearnerCheckpoint ck;
  learner_->SaveCheckpoint(&ck);
  *ck.mutable_env() = spec_.ToProto();
  ck.set_env_steps(loop_->env_steps());
  auto& n = *ck.mutable_counters();
  n["episodes"] = static_cast<double>(loop_->episodes());
  n["chunks_sent"] = static_cast<double>(adder_->chunks_sent());
  n["checkpoints"] = static_cast<double>(checkpoints_);
  n["wall_s"] = wall_offset_ + ToSeconds(Clock::now() - start_);
  n["update_fraction"] = update_fraction_;
  n["last_eval_steps"] = static_cast<double>(last_eval_steps_);
  n["last_log_steps"] = static_cast<double>(last_log_steps_);
  n["replay_inserts_total"] = static_cast<double>(table_->Stats().inserts_total());
  n["pretrain_evaluated"] = pretrain_evaluated_ ? 1.0 : 0.0;
  if (last_eval_) n["last_eval"] = *last_eval_;
  last_ckpt_steps_ = loop_->env_steps();
  COL_RETURN_IF_ERROR(WriteLearnerCheckpoint(dir + "/learner.ckpt", ck));
  spdlog::info("checkpoint {} at env step {}, update {}", checkpoints_, loop_->env_steps(),
               learner_->learner_step());
  return Status::Ok();
}

Status Run::Restore() {
  const std::string dir = CheckpointDir();
  COL_ASSIGN_OR_RETURN(LearnerCheckpoint ck, ReadLearnerCheckpoint(dir + "/learner.ckpt"));
  COL_RETURN_IF_ERROR(spec_.CheckCompatible(ck.env()).WithContext(dir + "/learner.ckpt"));
  COL_RETURN_IF_ERROR(replay::RestoreCheckpoint(dir + "/replay.ckpt", table_.get()));
  const auto& n = ck.counters();
  auto counter = [&n](const char* key) {
    auto it = n.find(key);
    return it == n.end() ? 0.0 : it->second;
  };
  if (static_cast<uint64_t>(counter("replay_inserts_total")) != table_->Stats().inserts_total()) {
    return DataLoss(fmt::format(
        "{}: replay.ckpt holds {} inserts but learner.ckpt expects {}: the two checkpoints are "
        "from different moments (a crash between their writes); delete {} to start over",
        dir, table_->Stats().inserts_total(), counter("replay_inserts_total"), dir));
  }
  COL_RETURN_IF_ERROR(learner_->LoadCheckpoint(ck));
  loop_->SetCounters(ck.env_steps(), static_cast<uint64_t>(counter("episodes")));
  adder_->set_next_sequence(static_cast<uint64_t>(counter("chunks_sent")));
  checkpoints_ = static_cast<uint64_t>(counter("checkpoints"));
  wall_offset_ = counter("wall_s");
  update_fraction_ = counter("update_fraction");
  last_eval_steps_ = static_cast<uint64_t>(counter("last_eval_steps"));
  last_log_steps_ = static_cast<uint64_t>(counter("last_log_steps"));
  last_ckpt_steps_ = ck.env_steps();
  pretrain_evaluated_ = counter("pretrain_evaluated") != 0.0;
  if (n.count("last_eval")) last_eval_ = counter("last_eval");
  rate_steps0_ = ck.env_steps();
  rate_updates0_ = learner_->learner_step();
  spdlog::info("resumed from {}: env step {}, update {}", dir, ck.env_steps(),
               learner_->learner_step());
  return Status::Ok();
}

}  // namespace

std::string ReplaySelectorFor(const TrainConfig& c) {
  if (!c.selector.empty()) return c.selector;
  if (c.learner.prioritized_replay) return "prioritized";
  if (c.learner.expert_fraction > 0.0) return "fixed_ratio";
  return "uniform";
}

Status ValidateTrainConfig(const TrainConfig& c) {
  COL_RETURN_IF_ERROR(ValidateConfig(c.learner));
  if (c.out.empty()) return InvalidArgument("out: a run folder is required (--out DIR)");
  if (c.env_steps < 0) return InvalidArgument("env_steps: must be >= 0");
  if (c.num_envs < 1 || c.num_envs > 1024) return InvalidArgument("num_envs: must be 1..1024");
  COL_RETURN_IF_ERROR(actors::ValidateNoiseConfig(
      {.kind = c.noise, .sigma = c.noise_sigma, .ou_theta = c.ou_theta}));
  if (c.env_steps_per_cycle < 1) return InvalidArgument("env_steps_per_cycle: must be >= 1");
  if (c.agent_capacity < 1) return InvalidArgument("agent_capacity: must be >= 1");
  if (c.min_replay_size < 1) return InvalidArgument("min_replay_size: must be >= 1");
  if (c.eval_episodes < 1) return InvalidArgument("eval_episodes: must be >= 1");
  if (c.eval_every < 0 || c.log_every < 0 || c.checkpoint_every < 0) {
    return InvalidArgument("eval_every, log_every, checkpoint_every: must be >= 0");
  }
  return Status::Ok();
}

Status RunTraining(const TrainConfig& config, const std::string& resolved_config_text,
                   const std::atomic<bool>* stop) {
  COL_RETURN_IF_ERROR(ValidateTrainConfig(config));
  Run run(config, stop);
  COL_RETURN_IF_ERROR(run.Setup(resolved_config_text));
  return run.Execute();
}

}  // namespace col::learner
