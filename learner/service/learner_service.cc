#include "learner/service/learner_service.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "envsim/environment.h"
#include "idl/base/clock.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/stats.pb.h"
#include "learner/col/col_learner.h"
#include "learner/train/metrics.h"
#include "learner/train/progress.h"
#include "replay/batch.h"

namespace col::learner {
namespace {

using Clock = std::chrono::steady_clock;

class LearnerProcess {
 public:
  LearnerProcess(const LearnerServiceConfig& c, const std::atomic<bool>& stop)
      : c_(c), t_(c.train), stop_(stop) {}
  Status Run(const std::string& config_text);

 private:
  Status Open(const std::string& config_text);
  Status WaitForReplay();
  Status Request(bool expert_only);
  // Receives batches; trains on each. Returns after at least one or ~100 ms.
  Status Pump(Phase phase);
  Status Publish();
  Status DrainEpisodes();
  Status WriteRow(std::optional<double> eval_mean, std::optional<double> eval_stderr);
  Status PublishStats();
  Status Checkpoint();
  Status Restore();
  bool Stopping() const { return stop_.load() || shutdown_; }
  const char* PhaseName() const { return in_pretrain_ ? "pretrain" : "train"; }
  void Progress(bool force);

  const LearnerServiceConfig& c_;
  const TrainConfig& t_;
  const std::atomic<bool>& stop_;
  bool shutdown_ = false;
  bool in_pretrain_ = true;
  envsim::EnvironmentSpec spec_;
  std::unique_ptr<CoLLearner> learner_;
  std::unique_ptr<RunWriter> writer_;
  std::unique_ptr<ProgressLine> progress_;
  std::unique_ptr<dds::Participant> participant_;
  std::optional<dds::Writer<SampleRequest>> requests_;
  std::optional<dds::Writer<WeightSnapshot>> weights_;
  std::optional<dds::Writer<PriorityUpdate>> priorities_;
  std::optional<dds::Writer<Stats>> stats_;
  std::optional<dds::Writer<Control>> control_out_;
  std::optional<dds::Reader<SampleBatch>> batches_;
  std::optional<dds::Reader<EpisodeSummary>> episodes_;
  std::optional<dds::Reader<Control>> control_;

  std::map<uint64_t, Clock::time_point> in_flight_;  // request id -> sent
  uint64_t next_request_ = 1;
  uint64_t version_ = 0;
  uint64_t env_steps_ = 0;  // replay's agent inserts, from the newest batch
  uint64_t batches_received_ = 0;
  uint64_t since_publish_ = 0;
  uint64_t last_log_steps_ = 0, last_ckpt_steps_ = 0;
  double train_return_sum_ = 0;
  int train_returns_ = 0;
  std::map<uint64_t, std::vector<double>> eval_returns_;  // learner step -> returns
  std::optional<double> last_eval_;
  UpdateStats last_stats_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point stats_t0_ = Clock::now();
  uint64_t stats_updates0_ = 0;
  double wall_offset_ = 0;
};

Status LearnerProcess::Open(const std::string& config_text) {
  COL_ASSIGN_OR_RETURN(auto probe, envsim::MakeEnvironment(t_.env));
  spec_ = probe->spec();
  CoLConfig lc = t_.learner;
  lc.seed = t_.seed;
  COL_ASSIGN_OR_RETURN(learner_, CoLLearner::Create(lc, spec_.obs_dim, spec_.action_dim));
  std::error_code ec;
  std::filesystem::create_directories(t_.out + "/checkpoints", ec);
  if (ec) return Unavailable(fmt::format("cannot create {}/checkpoints: {}", t_.out, ec.message()));
  {
    std::ofstream f(t_.out + "/config.toml");
    f << config_text;
  }
  const bool resume = t_.resume && std::filesystem::exists(t_.out + "/checkpoints/learner.ckpt");
  if (resume) COL_RETURN_IF_ERROR(Restore());
  COL_ASSIGN_OR_RETURN(writer_, RunWriter::Open(t_.out, resume));
  progress_ = std::make_unique<ProgressLine>(t_.progress_seconds, false);

  dds::ParticipantConfig pc = c_.dds;
  pc.name = "col-learner";
  COL_ASSIGN_OR_RETURN(participant_, dds::Participant::Create(pc));
  COL_ASSIGN_OR_RETURN(auto rq,
                       dds::Writer<SampleRequest>::Create(*participant_, dds::kSampleRequests));
  requests_.emplace(std::move(rq));
  COL_ASSIGN_OR_RETURN(auto w, dds::Writer<WeightSnapshot>::Create(*participant_, dds::kWeights));
  weights_.emplace(std::move(w));
  COL_ASSIGN_OR_RETURN(auto p,
                       dds::Writer<PriorityUpdate>::Create(*participant_, dds::kPriorities));
  priorities_.emplace(std::move(p));
  COL_ASSIGN_OR_RETURN(auto s, dds::Writer<Stats>::Create(*participant_, dds::kStats));
  stats_.emplace(std::move(s));
  COL_ASSIGN_OR_RETURN(auto ko, dds::Writer<Control>::Create(*participant_, dds::kControl));
  control_out_.emplace(std::move(ko));
  COL_ASSIGN_OR_RETURN(auto b,
                       dds::Reader<SampleBatch>::Create(*participant_, dds::kSampleBatches));
  batches_.emplace(std::move(b));
  COL_ASSIGN_OR_RETURN(auto e, dds::Reader<EpisodeSummary>::Create(*participant_, dds::kEpisodes));
  episodes_.emplace(std::move(e));
  COL_ASSIGN_OR_RETURN(auto k, dds::Reader<Control>::Create(*participant_, dds::kControl));
  control_.emplace(std::move(k));
  return Status::Ok();
}

Status LearnerProcess::WaitForReplay() {
  auto last_log = Clock::now() - std::chrono::hours(1);
  while (!Stopping() && (requests_->matched_readers() == 0 || batches_->matched_writers() == 0)) {
    if (ToSeconds(Clock::now() - last_log) >= 5.0) {
      spdlog::info("waiting for col-replay on domain {} (col/sample_requests)",
                   participant_->domain_id());
      last_log = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return Status::Ok();
}

Status LearnerProcess::Request(bool expert_only) {
  SampleRequest r;
  r.set_learner_id(c_.learner_id);
  r.set_request_id(next_request_++);
  r.set_batch_size(static_cast<uint32_t>(t_.learner.batch_size));
  r.set_expert_only(expert_only);
  r.set_timeout_ms(static_cast<uint32_t>(c_.request_timeout_ms));
  in_flight_[r.request_id()] = Clock::now();
  return requests_->Write(r);
}

Status LearnerProcess::Publish() {
  WeightSnapshot w = learner_->ActorSnapshot();
  w.set_version(++version_);
  w.set_learner_step(learner_->learner_step());
  w.set_phase(PhaseName());
  w.set_publish_time(UnixSeconds());
  since_publish_ = 0;
  return weights_->Write(w);
}

Status LearnerProcess::Pump(Phase phase) {
  // Keep max_in_flight requests outstanding; forget ones the replay never answered.
  const auto now = Clock::now();
  for (auto it = in_flight_.begin(); it != in_flight_.end();) {
    if (now - it->second > std::chrono::milliseconds(3 * c_.request_timeout_ms + 1000)) {
      it = in_flight_.erase(it);
    } else {
      ++it;
    }
  }
  while (static_cast<int>(in_flight_.size()) < c_.max_in_flight) {
    COL_RETURN_IF_ERROR(Request(phase == Phase::kPretrain));
  }
  COL_ASSIGN_OR_RETURN(auto batches, batches_->WaitTake(std::chrono::milliseconds(100)));
  for (const SampleBatch& sb : batches) {
    if (sb.learner_id() != c_.learner_id || in_flight_.erase(sb.request_id()) == 0) continue;
    env_steps_ = std::max<uint64_t>(env_steps_, sb.inserts_total());
    if (!sb.error().empty()) {
      spdlog::debug("replay could not serve request {}: {}", sb.request_id(), sb.error());
      continue;
    }
    auto batch = replay::BatchFromProto(sb);
    if (!batch.ok()) {
      spdlog::warn("bad batch from replay: {}", batch.status().ToString());
      continue;
    }
    ++batches_received_;
    COL_RETURN_IF_ERROR(learner_->Update(*batch, phase, &last_stats_));
    if (t_.learner.prioritized_replay && !last_stats_.td_error.empty()) {
      PriorityUpdate pu;
      pu.set_learner_id(c_.learner_id);
      for (int i = 0; i < batch->size; ++i) {
        pu.add_item_id(batch->item_id[static_cast<size_t>(i)]);
        pu.add_priority(std::fabs(last_stats_.td_error[static_cast<size_t>(i)]) + t_.per_epsilon);
      }
      COL_RETURN_IF_ERROR(priorities_->Write(pu));
    }
    if (!in_pretrain_ && ++since_publish_ >= static_cast<uint64_t>(c_.publish_every)) {
      COL_RETURN_IF_ERROR(Publish());
    }
  }
  return Status::Ok();
}

Status LearnerProcess::WriteRow(std::optional<double> eval_mean,
                                std::optional<double> eval_stderr) {
  MetricsRow row;
  row.env_steps = env_steps_;
  row.updates = learner_->learner_step();
  row.phase = PhaseName();
  row.wall_s = wall_offset_ + ToSeconds(Clock::now() - start_);
  if (train_returns_ > 0) row.train_return_mean = train_return_sum_ / train_returns_;
  train_return_sum_ = 0;
  train_returns_ = 0;
  row.eval_return_mean = eval_mean;
  row.eval_return_stderr = eval_stderr;
  row.loss_q = static_cast<float>(last_stats_.loss_q);
  row.loss_actor = static_cast<float>(last_stats_.loss_actor);
  row.loss_bc = static_cast<float>(last_stats_.loss_bc);
  row.q_mean = static_cast<float>(last_stats_.q_mean);
  return writer_->WriteMetrics(row);
}

Status LearnerProcess::DrainEpisodes() {
  COL_ASSIGN_OR_RETURN(auto episodes, episodes_->Take());
  for (const EpisodeSummary& e : episodes) {
    COL_RETURN_IF_ERROR(writer_->WriteEpisode(e));
    if (!e.evaluation()) {
      train_return_sum_ += e.episode_return();
      ++train_returns_;
      continue;
    }
    auto& v = eval_returns_[e.learner_step()];
    v.push_back(e.episode_return());
    if (static_cast<int>(v.size()) == t_.eval_episodes) {
      const MeanStderr m = ComputeMeanStderr(v);
      last_eval_ = m.mean;
      spdlog::info("evaluation of learner step {}: mean return {:.1f} +- {:.1f}", e.learner_step(),
                   m.mean, m.stderr_of_mean);
      COL_RETURN_IF_ERROR(WriteRow(m.mean, m.stderr_of_mean));
      eval_returns_.erase(e.learner_step());
    }
  }
  if (t_.log_every > 0 && env_steps_ - last_log_steps_ >= static_cast<uint64_t>(t_.log_every)) {
    last_log_steps_ = env_steps_;
    COL_RETURN_IF_ERROR(WriteRow(std::nullopt, std::nullopt));
  }
  return Status::Ok();
}

Status LearnerProcess::PublishStats() {
  const double dt = ToSeconds(Clock::now() - stats_t0_);
  if (dt < c_.stats_seconds) return Status::Ok();
  Stats s;
  s.set_source("col-learner");
  s.set_wall_time(UnixSeconds());
  LearnerStats* l = s.mutable_learner();
  l->set_step(learner_->learner_step());
  l->set_phase(PhaseName());
  l->set_weights_version(version_);
  l->set_updates_per_s(static_cast<double>(learner_->learner_step() - stats_updates0_) / dt);
  l->set_loss_q(static_cast<float>(last_stats_.loss_q));
  l->set_loss_actor(static_cast<float>(last_stats_.loss_actor));
  l->set_loss_bc(static_cast<float>(last_stats_.loss_bc));
  l->set_q_mean(static_cast<float>(last_stats_.q_mean));
  l->set_batches_received(batches_received_);
  l->set_requests_in_flight(static_cast<uint32_t>(in_flight_.size()));
  stats_t0_ = Clock::now();
  stats_updates0_ = learner_->learner_step();
  return stats_->Write(s);
}

void LearnerProcess::Progress(bool force) {
  progress_->Update(MakeProgressState(PhaseName(), env_steps_, static_cast<uint64_t>(t_.env_steps),
                                      *learner_, last_eval_),
                    force);
}

Status LearnerProcess::Checkpoint() {
  LearnerCheckpoint ck;
  learner_->SaveCheckpoint(&ck);
  *ck.mutable_env() = spec_.ToProto();
  ck.set_env_steps(env_steps_);
  ck.set_weights_version(version_);
  ck.set_phase(PhaseName());
  (*ck.mutable_counters())["wall_s"] = wall_offset_ + ToSeconds(Clock::now() - start_);
  last_ckpt_steps_ = env_steps_;
  return WriteLearnerCheckpoint(t_.out + "/checkpoints/learner.ckpt", ck);
}

Status LearnerProcess::Restore() {
  const std::string path = t_.out + "/checkpoints/learner.ckpt";
  COL_ASSIGN_OR_RETURN(LearnerCheckpoint ck, ReadLearnerCheckpoint(path));
  COL_RETURN_IF_ERROR(spec_.CheckCompatible(ck.env()).WithContext(path));
  COL_RETURN_IF_ERROR(learner_->LoadCheckpoint(ck));
  version_ = ck.weights_version();
  env_steps_ = ck.env_steps();
  last_ckpt_steps_ = last_log_steps_ = env_steps_;
  auto it = ck.counters().find("wall_s");
  if (it != ck.counters().end()) wall_offset_ = it->second;
  spdlog::info("resumed from {}: update {}, weights version {}, env step {}", path,
               learner_->learner_step(), version_, env_steps_);
  return Status::Ok();
}

Status LearnerProcess::Run(const std::string& config_text) {
  COL_RETURN_IF_ERROR(Open(config_text));
  spdlog::info("col-learner: variant {} on {}, domain {}, {} requests in flight",
               t_.learner.variant, t_.env, participant_->domain_id(), c_.max_in_flight);
  COL_RETURN_IF_ERROR(WaitForReplay());
  const uint64_t pretrain_total = t_.learner.pretrain_loss == PhaseLoss::kNone
                                      ? 0
                                      : static_cast<uint64_t>(t_.learner.pretrain_steps);
  in_pretrain_ = learner_->pretrain_steps_done() < pretrain_total;
  if (in_pretrain_) {
    spdlog::info("pre-training: {} updates on all-expert batches", pretrain_total);
    while (!Stopping() && learner_->pretrain_steps_done() < pretrain_total) {
      COL_RETURN_IF_ERROR(Pump(Phase::kPretrain));
      COL_RETURN_IF_ERROR(PublishStats());
      Progress(false);
    }
    in_flight_.clear();  // late expert-only answers are ignored by request id
  }
  in_pretrain_ = false;
  if (!Stopping()) {
    COL_RETURN_IF_ERROR(Publish());
    COL_RETURN_IF_ERROR(Checkpoint());
    spdlog::info("RL phase: weights version {} published", version_);
  }
  const bool learns = t_.learner.train_loss != PhaseLoss::kNone;
  while (!Stopping() && env_steps_ < static_cast<uint64_t>(t_.env_steps)) {
    if (learns) {
      COL_RETURN_IF_ERROR(Pump(Phase::kTrain));
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    COL_RETURN_IF_ERROR(DrainEpisodes());
    COL_RETURN_IF_ERROR(PublishStats());
    COL_ASSIGN_OR_RETURN(auto commands, control_->Take());
    for (const Control& k : commands) {
      if (k.command() == CONTROL_SHUTDOWN && k.sender() != "col-learner" &&
          (k.target().empty() || k.target() == "col-learner")) {
        shutdown_ = true;
      }
    }
    if (t_.checkpoint_every > 0 &&
        env_steps_ - last_ckpt_steps_ >= static_cast<uint64_t>(t_.checkpoint_every)) {
      COL_RETURN_IF_ERROR(Checkpoint());
    }
    Progress(false);
  }
  // Collect the evaluations still arriving for a moment, then checkpoint.
  const auto until = Clock::now() + std::chrono::seconds(1);
  while (Clock::now() < until) {
    COL_RETURN_IF_ERROR(DrainEpisodes());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  COL_RETURN_IF_ERROR(Checkpoint());
  Progress(true);
  if (!stop_.load() && c_.shutdown_at_end) {
    Control k;
    k.set_command(CONTROL_SHUTDOWN);
    k.set_sender("col-learner");
    k.set_sequence(1);
    COL_RETURN_IF_ERROR(control_out_->Write(k));
    (void)control_out_->WaitForAcknowledgments(std::chrono::seconds(2));
    spdlog::info("env-step budget {} reached: shutdown sent", t_.env_steps);
  }
  return Status::Ok();
}

}  // namespace

Status RunLearner(const LearnerServiceConfig& config, const std::string& resolved_config_text,
                  const std::atomic<bool>& stop) {
  COL_RETURN_IF_ERROR(ValidateTrainConfig(config.train));
  if (config.max_in_flight < 1) return InvalidArgument("max_in_flight: must be >= 1");
  if (config.publish_every < 1) return InvalidArgument("publish_every: must be >= 1");
  LearnerProcess p(config, stop);
  return p.Run(resolved_config_text);
}

}  // namespace col::learner
