#include "learner/service/learner_service.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string_view>
#include <thread>

#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "idl/base/clock.h"
#include "idl/base/main_runner.h"
#include "idl/base/nonce.h"
#include "idl/base/stall_watch.h"
#include "idl/dds/control.h"
#include "idl/dds/dds_replay_client.h"
#include "idl/dds/endpoints.h"
#include "idl/dds/reader.h"
#include "idl/dds/sole_writer.h"
#include "idl/dds/stats_publisher.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/stats.pb.h"
#include "learner/dapg/on_policy_episodes.h"
#include "learner/learner.h"
#include "learner/service/weights_hold.h"
#include "learner/train/metrics.h"
#include "learner/train/progress.h"

namespace col::learner {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::string_view kName = "col-learner";  // role and address on col/control, col/stats
constexpr auto kHousekeepingPeriod = std::chrono::milliseconds(5);
// Rows one on-policy request takes from the queue (DAPG): the queue serves a
// request once this many rows wait, and the actors keep adding.
constexpr int kOnPolicyRows = 100;

class LearnerProcess {
 public:
  LearnerProcess(const LearnerServiceConfig& c, const std::atomic<bool>& stop)
      : c_(c), t_(c.train), stop_(stop) {}
  Status Run(const std::string& config_text);

 private:
  Status Open(const std::string& config_text);
  Status WaitForReplay();
  // The RL phase of the CoL family: a batch and an update whenever the replay
  // serves one, snapshots every publish_every updates.
  Status TrainOffPolicy();
  // DAPG's RL phase: complete episodes of the published policy version from the
  // queue (OnPolicyEpisodes), an iteration on trajectories_per_iteration of them,
  // then the new version published at once.
  Status TrainOnPolicy();
  // Checkpoints when env steps or seconds since the last one say so.
  Status CheckpointIfDue();
  // Everything between updates: episodes (RL phase), stats, control, progress. At
  // most every kHousekeepingPeriod while batches keep coming (each DDS take costs
  // a little; the updates come first), and whenever a Step found no batch.
  Status Housekeeping(bool rl, bool force);
  Status DrainEpisodes();
  Status PublishStats();
  Status PollControl();
  Status Checkpoint();
  bool Stopping() const { return stop_.load() || shutdown_; }
  std::string CheckpointPath() const { return t_.out + "/checkpoints/learner.ckpt"; }
  void Progress(bool force);
  // Logs once when batches stop coming (with what the learner waits for) and when
  // they are back; a silence that was this process's own gap is not counted.
  void SayStalls(bool stepped, StallWatch* batches, RunGapWatch* loop_gap, uint64_t* gaps_seen);

  const LearnerServiceConfig& c_;
  const TrainConfig& t_;
  const std::atomic<bool>& stop_;
  bool shutdown_ = false;
  EnvironmentSpec spec_;  // of t_.env
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::DdsReplayClient> replay_;
  std::unique_ptr<Learner> learner_;
  std::unique_ptr<ProgressLine> progress_;
  std::optional<dds::Writer<WeightSnapshot>> weights_;
  std::optional<dds::StatsPublisher> stats_;
  std::optional<dds::Writer<Control>> control_out_;
  std::optional<dds::Reader<EpisodeSummary>> episodes_;
  std::optional<dds::Reader<Control>> control_;
  uint64_t last_log_steps_ = 0, last_ckpt_steps_ = 0;
  Clock::time_point last_ckpt_time_ = Clock::now();
  const uint64_t incarnation_ = NewNonce();  // WeightSnapshot.learner_incarnation
  RunGapMonitor run_gaps_{"col-learner", std::chrono::seconds(5)};
  uint64_t stats_updates0_ = 0;  // learner step at the previous stats report
  Clock::time_point next_housekeeping_ = Clock::now();
  WeightsHold weights_hold_{std::chrono::milliseconds(c_.weights_hold_ms)};
};

Status LearnerProcess::Open(const std::string& config_text) {
  COL_ASSIGN_OR_RETURN(spec_, FlagValueError(envsim::EnvironmentSpecFor(t_.env)));
  const EnvironmentSpec& spec = spec_;

  dds::ParticipantConfig pc = c_.dds;
  pc.name = std::string(kName);
  COL_ASSIGN_OR_RETURN(participant_, dds::Participant::Create(pc));
  // Before any request reaches the replay: a second learner would train from it too.
  COL_RETURN_IF_ERROR(dds::CheckSoleWriter(
      *participant_, dds::kWeights.spec, WeightSnapshot(), kName,
      std::chrono::milliseconds(static_cast<int64_t>(c_.exclusive_check_seconds * 1000))));
  // On-policy batches must come in queue order: one request at a time.
  const int in_flight = IsDapg(t_) ? 1 : c_.max_in_flight;
  COL_ASSIGN_OR_RETURN(replay_, dds::DdsReplayClient::Create(
                                    *participant_, {.sample = true,
                                                    .learner_id = c_.learner_id,
                                                    .max_in_flight = in_flight,
                                                    .request_timeout_ms = c_.request_timeout_ms}));
  COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kWeights, &weights_));
  COL_ASSIGN_OR_RETURN(
      auto stats, dds::StatsPublisher::Create(*participant_, std::string(kName), c_.stats_seconds));
  stats_.emplace(std::move(stats));
  // Only a learner that ends the run writes col/control (under col-launch the
  // launcher does, and with DDS Security only the launcher's identity may).
  if (c_.shutdown_at_end)
    COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kControl, &control_out_));
  COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kEpisodes, &episodes_));
  COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kControl, &control_));

  LearnerOptions lo;
  lo.env_steps = [this] { return replay_->inserts_total(); };
  lo.publish = [this](const WeightSnapshot& snapshot) {
    WeightSnapshot stamped = snapshot;
    stamped.set_learner_incarnation(incarnation_);
    COL_RETURN_IF_ERROR(weights_->Write(stamped));
    weights_hold_.Published(Clock::now());
    return Status::Ok();
  };
  lo.publish_every = c_.publish_every;
  lo.publish_ready = [this] {
    const uint64_t timeouts = weights_hold_.timeouts();
    const bool ready = weights_hold_.Ready(Clock::now(), [this] {
      return weights_->WaitForAcknowledgments(std::chrono::milliseconds(0)).ok();
    });
    if (timeouts == 0 && weights_hold_.timeouts() == 1) {
      spdlog::warn(
          "weights version {} not acknowledged by every reader within {} ms: publishing the "
          "next anyway (a weights reader is stopped, cut off or on a lossy link; counted in "
          "col/stats, said once)",
          learner_->weights_version(), c_.weights_hold_ms);
    }
    return ready;
  };
  lo.sample_timeout = std::chrono::milliseconds(100);
  if (IsDapg(t_) && !t_.demos.empty()) {
    // DAPG's augmented gradient uses every demonstration each iteration.
    COL_ASSIGN_OR_RETURN(envsim::DemoFile demos, envsim::ReadDemoFile(t_.demos, &spec));
    if (!demos.warning.empty()) spdlog::warn("{}", demos.warning);
    lo.demonstrations = DemonstrationBatch(demos.episodes, spec);
  }
  // The evaluator reports at any moment: its results fill the next log row.
  lo.eval_with_next_row = t_.log_every > 0;
  COL_ASSIGN_OR_RETURN(learner_, Learner::Create(t_, spec, replay_.get(), lo));

  std::error_code ec;
  std::filesystem::create_directories(t_.out + "/checkpoints", ec);
  if (ec) return Unavailable(fmt::format("cannot create {}/checkpoints: {}", t_.out, ec.message()));
  {
    std::ofstream f(t_.out + "/config.toml");
    f << config_text;
  }
  const bool resume = t_.resume && std::filesystem::exists(CheckpointPath());
  if (resume) {
    COL_ASSIGN_OR_RETURN(LearnerCheckpoint ck, ReadLearnerCheckpoint(CheckpointPath()));
    COL_RETURN_IF_ERROR(learner_->Restore(ck).WithContext(CheckpointPath()));
    last_ckpt_steps_ = last_log_steps_ = ck.env_steps();
    spdlog::info("resumed from {}: update {}, weights version {}, env step {}", CheckpointPath(),
                 learner_->learner_step(), learner_->weights_version(), ck.env_steps());
  }
  COL_RETURN_IF_ERROR(learner_->OpenRunFiles(resume));
  progress_ = std::make_unique<ProgressLine>(t_.progress_seconds, false, last_log_steps_,
                                             learner_->learner_step());
  return Status::Ok();
}

Status LearnerProcess::WaitForReplay() {
  auto last_log = Clock::now() - std::chrono::hours(1);
  while (!Stopping() && !replay_->connected()) {
    if (ToSeconds(Clock::now() - last_log) >= 5.0) {
      spdlog::info("waiting for col-replay on domain {} (col/sample_requests)",
                   participant_->domain_id());
      last_log = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return Status::Ok();
}

Status LearnerProcess::DrainEpisodes() {
  COL_ASSIGN_OR_RETURN(auto episodes, episodes_->Take());
  for (const EpisodeSummary& e : episodes) COL_RETURN_IF_ERROR(learner_->ObserveEpisode(e));
  const uint64_t steps = replay_->inserts_total();
  // The row at the budget is Finish's, once the last evaluations are in.
  if (t_.log_every > 0 && steps < static_cast<uint64_t>(t_.env_steps) &&
      steps - last_log_steps_ >= static_cast<uint64_t>(t_.log_every)) {
    last_log_steps_ = steps;
    COL_RETURN_IF_ERROR(learner_->WriteRow());
  }
  return Status::Ok();
}

Status LearnerProcess::PublishStats() {
  return stats_->MaybePublish([this](Stats& s, double interval_s) {
    const UpdateStats& u = learner_->last_stats();
    LearnerStats* l = s.mutable_learner();
    l->set_step(learner_->learner_step());
    l->set_phase(learner_->phase_name());
    l->set_weights_version(learner_->weights_version());
    l->set_updates_per_s(static_cast<double>(learner_->learner_step() - stats_updates0_) /
                         interval_s);
    l->set_loss_q(static_cast<float>(u.loss_q));
    l->set_loss_actor(static_cast<float>(u.loss_actor));
    l->set_loss_bc(static_cast<float>(u.loss_bc));
    l->set_q_mean(static_cast<float>(u.q_mean));
    l->set_batches_received(replay_->batches_received());
    l->set_requests_in_flight(static_cast<uint32_t>(replay_->requests_in_flight()));
    l->set_weights_held(weights_hold_.held());
    l->set_weights_hold_timeouts(weights_hold_.timeouts());
    stats_updates0_ = learner_->learner_step();
  });
}

Status LearnerProcess::PollControl() {
  COL_ASSIGN_OR_RETURN(auto commands, control_->TakeReceived());
  for (const auto& k : commands) {
    if (dds::IsShutdownFor(k, kName, participant_->config().control_from)) shutdown_ = true;
  }
  return Status::Ok();
}

void LearnerProcess::Progress(bool force) {
  progress_->Update(learner_->Progress(static_cast<uint64_t>(t_.env_steps)), force);
}

void LearnerProcess::SayStalls(bool stepped, StallWatch* batches, RunGapWatch* loop_gap,
                               uint64_t* gaps_seen) {
  const auto now = Clock::now();
  if (const uint64_t gaps = run_gaps_.gaps(); loop_gap->Tick(now) || gaps != *gaps_seen) {
    // This process did not run (the monitor may say so after this loop noticed) or
    // this loop was held up: that was not the replay's silence.
    *gaps_seen = gaps;
    batches->Reset(now);
    return;
  }
  if (stepped) {
    if (const auto missing = batches->Arrived(now)) {
      spdlog::info("batches from col-replay again after {:.1f} s (update {})", ToSeconds(*missing),
                   learner_->learner_step());
    }
  } else if (batches->StalledNow(now)) {
    spdlog::warn(
        "no batch from col-replay for {:.0f} s at update {} ({} requests in flight, col-replay "
        "{}, {} inserts so far): waiting for a stopped or cut-off col-replay, or for inserts "
        "its rate limiter needs",
        ToSeconds(batches->missing_for(now)), learner_->learner_step(),
        replay_->requests_in_flight(), replay_->connected() ? "matched" : "not matched",
        replay_->inserts_total());
  }
}

Status LearnerProcess::Housekeeping(bool rl, bool force) {
  const auto now = Clock::now();
  if (!force && now < next_housekeeping_) return Status::Ok();
  next_housekeeping_ = now + kHousekeepingPeriod;
  if (rl) COL_RETURN_IF_ERROR(DrainEpisodes());
  COL_RETURN_IF_ERROR(PublishStats());
  COL_RETURN_IF_ERROR(PollControl());
  Progress(false);
  return Status::Ok();
}

Status LearnerProcess::Checkpoint() {
  COL_ASSIGN_OR_RETURN(LearnerCheckpoint ck, learner_->MakeCheckpoint());
  ck.set_phase(learner_->phase_name());
  last_ckpt_steps_ = ck.env_steps();
  last_ckpt_time_ = Clock::now();
  return WriteLearnerCheckpoint(CheckpointPath(), ck);
}

Status LearnerProcess::CheckpointIfDue() {
  const bool by_steps = t_.checkpoint_every > 0 && replay_->inserts_total() - last_ckpt_steps_ >=
                                                       static_cast<uint64_t>(t_.checkpoint_every);
  const bool by_time = c_.checkpoint_seconds > 0 &&
                       ToSeconds(Clock::now() - last_ckpt_time_) >= c_.checkpoint_seconds;
  if (by_steps || by_time) return Checkpoint();
  return Status::Ok();
}

Status LearnerProcess::TrainOffPolicy() {
  const bool learns = t_.learner.train_loss != PhaseLoss::kNone;
  StallWatch batches(std::chrono::seconds(5), Clock::now());
  RunGapWatch loop_gap(std::chrono::seconds(3), Clock::now());
  uint64_t gaps_seen = run_gaps_.gaps();
  while (!Stopping() && replay_->inserts_total() < static_cast<uint64_t>(t_.env_steps)) {
    bool stepped = false;
    if (learns) {
      COL_ASSIGN_OR_RETURN(stepped, learner_->Step(Phase::kTrain));
      SayStalls(stepped, &batches, &loop_gap, &gaps_seen);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    COL_RETURN_IF_ERROR(Housekeeping(/*rl=*/true, /*force=*/!stepped));
    COL_RETURN_IF_ERROR(CheckpointIfDue());
  }
  return Status::Ok();
}

Status LearnerProcess::TrainOnPolicy() {
  const int n = t_.dapg.trajectories_per_iteration;
  OnPolicyEpisodes episodes(spec_.obs_dim, spec_.action_dim);
  episodes.Expect(learner_->weights_version());
  const SampleSpec request{
      .batch_size = kOnPolicyRows, .expert_only = false, .timeout = std::chrono::milliseconds(100)};
  Batch batch;
  auto last_log = Clock::now();
  while (!Stopping() && replay_->inserts_total() < static_cast<uint64_t>(t_.env_steps)) {
    COL_ASSIGN_OR_RETURN(const bool got, replay_->Sample(request, &batch));
    if (got) COL_RETURN_IF_ERROR(episodes.Add(batch));
    if (episodes.complete() >= n) {
      const Batch iteration = episodes.Take(n);
      double returns = 0;
      for (const float r : iteration.reward) returns += r;
      COL_RETURN_IF_ERROR(learner_->Train(iteration, Phase::kTrain));
      COL_RETURN_IF_ERROR(learner_->Publish());
      const UpdateStats& u = learner_->last_stats();
      spdlog::info(
          "DAPG iteration on {} episodes of weights version {} ({} steps, mean return {:.1f}): "
          "kl {:.4f}, baseline mse {:.3g}; weights version {} published ({} rows of older "
          "versions dropped so far)",
          n, episodes.expected(), iteration.size, returns / n, u.loss_actor, u.loss_q,
          learner_->weights_version(), episodes.dropped_rows());
      episodes.Expect(learner_->weights_version());
      last_log = Clock::now();
    } else if (ToSeconds(Clock::now() - last_log) >= 30.0) {
      spdlog::info(
          "DAPG: {} of the {} episodes an iteration needs are in for weights version {} ({} "
          "running)",
          episodes.complete(), n, episodes.expected(), episodes.in_progress());
      last_log = Clock::now();
    }
    COL_RETURN_IF_ERROR(Housekeeping(/*rl=*/true, /*force=*/!got));
    COL_RETURN_IF_ERROR(CheckpointIfDue());
  }
  return Status::Ok();
}

Status LearnerProcess::Run(const std::string& config_text) {
  COL_RETURN_IF_ERROR(Open(config_text));
  spdlog::info("col-learner: variant {} on {}, domain {}, {} requests in flight",
               t_.learner.variant, t_.env, participant_->domain_id(),
               IsDapg(t_) ? 1 : c_.max_in_flight);
  COL_RETURN_IF_ERROR(WaitForReplay());
  COL_RETURN_IF_ERROR(
      learner_->Pretrain([this] { return Stopping(); },
                         [this] { return Housekeeping(/*rl=*/false, /*force=*/false); }));
  learner_->StartRl();
  if (!Stopping()) {
    COL_RETURN_IF_ERROR(learner_->Publish());
    COL_RETURN_IF_ERROR(Checkpoint());
    spdlog::info("RL phase: weights version {} published", learner_->weights_version());
  }
  COL_RETURN_IF_ERROR(IsDapg(t_) ? TrainOnPolicy() : TrainOffPolicy());
  // Collect the evaluations still arriving for a moment, then the final row and checkpoint.
  const auto until = Clock::now() + std::chrono::seconds(1);
  while (Clock::now() < until) {
    COL_RETURN_IF_ERROR(DrainEpisodes());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  COL_RETURN_IF_ERROR(learner_->Finish());
  COL_RETURN_IF_ERROR(Checkpoint());
  Progress(true);
  if (!stop_.load() && c_.shutdown_at_end) {
    Control k;
    k.set_command(CONTROL_SHUTDOWN);
    k.set_sender(std::string(kName));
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
  if (config.weights_hold_ms < 0) return InvalidArgument("weights_hold_ms: must be >= 0");
  if (config.stats_seconds <= 0) return InvalidArgument("stats_seconds: must be positive");
  LearnerProcess p(config, stop);
  return p.Run(resolved_config_text);
}

}  // namespace col::learner
