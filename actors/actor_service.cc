#include "actors/actor_service.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "actors/actor.h"
#include "actors/credit_pacer.h"
#include "actors/environment_loop.h"
#include "actors/evaluation_schedule.h"
#include "envsim/environment.h"
#include "idl/base/clock.h"
#include "idl/base/log.h"
#include "idl/base/main_runner.h"
#include "idl/base/stall_watch.h"
#include "idl/dds/control.h"
#include "idl/dds/dds_replay_client.h"
#include "idl/dds/dds_variable_client.h"
#include "idl/dds/endpoints.h"
#include "idl/dds/reader.h"
#include "idl/dds/stats_publisher.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/credit.pb.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/stats.pb.h"

namespace col::actors {
namespace {

using Clock = std::chrono::steady_clock;

// The p-th fraction (0..1) of `v` (reordered), by nth_element.
double Percentile(std::vector<double> v, double p) {
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

class ActorProcess {
 public:
  ActorProcess(const ActorServiceConfig& c, const std::atomic<bool>& stop) : c_(c), stop_(stop) {}
  Status Run();

 private:
  Status Open();
  // Takes every waiting snapshot and swaps the newest in. True when one arrived.
  // An on-policy actor (noise "policy") does so only between episodes.
  Result<bool> PollWeights();
  // Applies CONTROL_SHUTDOWN.
  Status PollControl();
  Status PublishStats();
  // True when the actor may step now (always, without pacing by credit).
  Result<bool> MayStep();
  // Writes `chunk` to col/transitions, retrying while the replay holds it back.
  Status SendChunk(const TransitionChunk& chunk);
  // After a new credit message: forgets what the replay holds durably and sends
  // again what it lacks (RetainedChunks).
  Status ResendIfDue();
  Status RunTraining();
  Status RunEvaluator();
  bool Stopping() const { return stop_.load() || shutdown_; }
  // On col/control: "col-actor/<id>" (evaluators too: they have ids of their own).
  std::string Address() const { return fmt::format("col-actor/{}", c_.actor_id); }
  std::string Name() const {
    return fmt::format("col-actor/{}{}", c_.actor_id, c_.evaluator ? " (evaluator)" : "");
  }

  const ActorServiceConfig& c_;
  const std::atomic<bool>& stop_;
  bool shutdown_ = false;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::DdsReplayClient> replay_;  // training actors: col/transitions
  std::unique_ptr<dds::DdsVariableClient> variables_;
  std::optional<dds::Writer<EpisodeSummary>> episodes_;
  std::optional<dds::StatsPublisher> stats_;
  std::optional<dds::Reader<Control>> control_;
  std::unique_ptr<CreditPacer> pacer_;                        // training actors with pace_by_credit
  std::optional<dds::Writer<Demonstration>> demonstrations_;  // with a pilot seat
  std::unique_ptr<PilotSeat> seat_;                           // training actors with pilot_seat
  int num_envs_ = 1;
  std::unique_ptr<ChunkAdder> adder_;
  std::unique_ptr<RetainedChunks> retained_;  // training actors paced by credit
  uint64_t credits_handled_ = 0;              // pacer_->credits_taken() at the last ResendIfDue
  uint64_t dropped_logged_ = 0;               // retained_->dropped_chunks() last logged
  EveryPeriod retention_log_{std::chrono::seconds(60)};
  std::unique_ptr<InterventionAdder> interventions_;
  std::unique_ptr<Actor> actor_;
  std::unique_ptr<EnvironmentLoop> loop_;
  double last_latency_ms_ = 0;
  std::vector<double> latencies_ms_;
  uint64_t stats_steps0_ = 0;  // env steps at the previous stats report
  uint64_t incarnation_ = 0;   // this process's nonce (chunks and intervention segments)
  uint64_t backpressure_waits_ = 0;
  std::optional<Clock::time_point> stopping_since_;  // first write retry after the stop
  EveryPeriod backpressure_log_{std::chrono::seconds(30)};
};

Status ActorProcess::Open() {
  dds::ParticipantConfig pc = c_.dds;
  pc.name = Name();
  COL_ASSIGN_OR_RETURN(participant_, dds::Participant::Create(pc));
  if (!c_.evaluator) {
    // Short write deadline: a held-back chunk is retried by the adder's sink, which
    // checks for shutdown between tries. An evaluator sends no transitions and has
    // no writer: the replay counts matched writers as actors sharing its credit.
    COL_ASSIGN_OR_RETURN(replay_, dds::DdsReplayClient::Create(*participant_, {.insert = true}));
  }
  COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kEpisodes, &episodes_));
  COL_ASSIGN_OR_RETURN(auto stats,
                       dds::StatsPublisher::Create(*participant_, Name(), c_.stats_seconds));
  stats_.emplace(std::move(stats));
  COL_ASSIGN_OR_RETURN(variables_, dds::DdsVariableClient::Create(*participant_));
  COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kControl, &control_));

  std::vector<std::unique_ptr<envsim::Environment>> envs;
  const int n = c_.evaluator ? 1 : c_.num_envs;
  num_envs_ = n;
  for (int i = 0; i < n; ++i) {
    if (c_.make_env) {
      COL_ASSIGN_OR_RETURN(auto env, c_.make_env());
      envs.push_back(std::move(env));
    } else {
      COL_ASSIGN_OR_RETURN(auto env, FlagValueError(envsim::MakeEnvironment(c_.env)));
      envs.push_back(std::move(env));
    }
  }
  const EnvironmentSpec spec = envs.front()->spec();
  if (c_.make_env && spec.name != c_.env) {
    return InvalidArgument("the actor's environment is '" + spec.name + "', --env is '" + c_.env +
                           "'");
  }
  if (!c_.evaluator) {
    // The replay's rate limiter holds inserts back when the learner is behind; a
    // chunk is then retried until it is accepted or the actor stops, never dropped.
    AdderConfig adder = c_.adder;
    adder.incarnation = NewIncarnation();  // a restart after a crash is new data, not a retransmit
    incarnation_ = adder.incarnation;
    if (c_.pace_by_credit) {
      COL_ASSIGN_OR_RETURN(
          pacer_, CreditPacer::Create(*participant_, c_.actor_id, c_.credit, incarnation_));
      if (c_.retention.max_bytes > 0) retained_ = std::make_unique<RetainedChunks>(c_.retention);
    }
    adder_ =
        std::make_unique<ChunkAdder>(c_.actor_id, spec, n, adder, [this](TransitionChunk&& chunk) {
          if (retained_) retained_->Sent(chunk, Clock::now());
          return SendChunk(chunk);
        });
  }
  if (!c_.evaluator && c_.pilot_seat) {
    COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kDemonstrations, &demonstrations_));
    COL_ASSIGN_OR_RETURN(seat_, PilotSeat::Create(*participant_, c_.actor_id, spec, c_.pilot));
    InterventionAdderConfig ic = c_.interventions;
    ic.incarnation = incarnation_;
    interventions_ =
        std::make_unique<InterventionAdder>(c_.actor_id, spec, ic, [this](Demonstration&& demo) {
          // Reliable KeepAll: a write that times out (the replay's reader full) is retried.
          for (;;) {
            Status s = demonstrations_->Write(demo);
            if (s.code() != StatusCode::kDeadlineExceeded || Stopping()) return s;
            COL_RETURN_IF_ERROR(PollControl());
          }
        });
  }
  auto on_episode = [this](const EpisodeSummary& e) {
    Status s = episodes_->Write(e);
    if (!s.ok()) spdlog::warn("episode summary not sent: {}", s.ToString());
  };
  LoopConfig lc{.actor_id = c_.actor_id, .seed = c_.seed, .noise = c_.noise};
  if (c_.evaluator) lc.noise.kind = "none";
  actor_ = std::make_unique<Actor>(variables_.get(), adder_.get(), interventions_.get());
  loop_ = std::make_unique<EnvironmentLoop>(std::move(envs), actor_.get(), lc, on_episode);
  loop_->set_cockpit(seat_.get());
  return Status::Ok();
}

Status ActorProcess::SendChunk(const TransitionChunk& chunk) {
  for (;;) {
    Status s = replay_->Insert(chunk);
    if (s.code() != StatusCode::kDeadlineExceeded) return s;
    // Between steps here: keep the newest weights and shutdown requests current.
    COL_RETURN_IF_ERROR(PollControl());
    COL_RETURN_IF_ERROR(PollWeights().status());
    COL_RETURN_IF_ERROR(PublishStats());
    // Stopping: the replay, told on the same shutdown, takes the last chunks past its
    // rate limiter; give it a few seconds.
    if (Stopping()) {
      if (!stopping_since_) stopping_since_ = Clock::now();
      if (Clock::now() - *stopping_since_ > std::chrono::seconds(5)) return s;
    }
    ++backpressure_waits_;
    if (backpressure_log_.ShouldLog("backpressure")) {
      spdlog::info(
          "col-replay is holding transitions back (learner behind the "
          "update-to-data ratio); retrying");
    }
  }
}

Status ActorProcess::ResendIfDue() {
  if (!retained_ || pacer_->credits_taken() == credits_handled_) return Status::Ok();
  credits_handled_ = pacer_->credits_taken();
  const uint64_t restarts = retained_->replay_restarts();
  const auto again =
      retained_->Update(*pacer_->gate().credit(), pacer_->gate().Grant(), Clock::now());
  if (retained_->dropped_chunks() != dropped_logged_ && retention_log_.ShouldLog("dropped")) {
    spdlog::warn(
        "{} chunks ({} transitions) dropped from the {} MiB kept for a replay restart since "
        "start: the replay's checkpoints are too far apart for this rate; a replay crash "
        "now would lose them",
        retained_->dropped_chunks(), retained_->dropped_steps(), c_.retention.max_bytes >> 20);
    dropped_logged_ = retained_->dropped_chunks();
  }
  if (again.empty()) return Status::Ok();
  if (retained_->lost_again()) {
    // Seen once in CI after col-replay was stopped 30 s: one actor's writer stayed
    // matched, its chunks and their copies never arrived, and the other actor's did.
    spdlog::warn(
        "col-replay still lacks chunks {}..{} that were sent to it again {} ms ago, while its "
        "credit keeps coming ({} readers matched): opening a new col/transitions writer",
        again.front()->sequence(), again.back()->sequence(), c_.retention.resend_after.count(),
        replay_->insert_readers());
    COL_RETURN_IF_ERROR(replay_->ReopenInsertWriter());
    // Not matched within 2 s (the replay went away meanwhile): these copies may be
    // lost as well, and go again at the next resend.
    (void)replay_->WaitForInsertReaders(std::chrono::seconds(2));
  }
  spdlog::info("sending {} chunks (sequences {}..{}) again: {} ({} readers matched)", again.size(),
               again.front()->sequence(), again.back()->sequence(),
               retained_->replay_restarts() != restarts
                   ? "col-replay was restarted and its checkpoint lacks them"
                   : "col-replay lacks them (lost on the way)",
               replay_->insert_readers());
  for (const TransitionChunk* chunk : again) {
    Status s = SendChunk(*chunk);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

Result<bool> ActorProcess::PollWeights() {
  // On-policy (DAPG's Gaussian policy): an episode is acted by one policy version
  // from its first step to its last, so the learner can keep or drop it whole.
  if (c_.noise.kind == "policy" && !c_.evaluator && loop_ != nullptr &&
      !loop_->between_episodes()) {
    return false;
  }
  COL_ASSIGN_OR_RETURN(const bool updated, actor_->Update());
  if (!updated) return false;
  spdlog::debug("acting with weights version {} (learner step {})", actor_->policy_version(),
                actor_->learner_step());
  if (actor_->weights_publish_time() > 0) {
    last_latency_ms_ = (UnixSeconds() - actor_->weights_publish_time()) * 1e3;
    latencies_ms_.push_back(last_latency_ms_);
  }
  return true;
}

Status ActorProcess::PollControl() {
  COL_ASSIGN_OR_RETURN(auto commands, control_->TakeReceived());
  for (const auto& k : commands) {
    if (dds::IsShutdownFor(k, Address(), participant_->config().control_from)) {
      spdlog::info("shutdown requested by {}", k.message.sender());
      shutdown_ = true;
    }
  }
  return Status::Ok();
}

Status ActorProcess::PublishStats() {
  return stats_->MaybePublish([this](Stats& s, double interval_s) {
    const auto now = Clock::now();
    ActorStats* a = s.mutable_actor();
    a->set_actor_id(c_.actor_id);
    a->set_env_steps(loop_->env_steps());
    a->set_episodes(loop_->episodes());
    a->set_policy_version(actor_->policy_version());
    a->set_policy_lag(actor_->newest_version() -
                      std::min(actor_->newest_version(), actor_->policy_version()));
    a->set_env_steps_per_s(static_cast<double>(loop_->env_steps() - stats_steps0_) / interval_s);
    a->set_chunks_sent(adder_ ? adder_->chunks_sent() : 0);
    a->set_evaluator(c_.evaluator);
    a->set_weights_received(actor_->weights_received());
    a->set_weights_latency_ms(last_latency_ms_);
    if (!latencies_ms_.empty()) {
      a->set_weights_latency_p50_ms(Percentile(latencies_ms_, 0.5));
      a->set_weights_latency_p90_ms(Percentile(latencies_ms_, 0.9));
    }
    a->set_write_retries(backpressure_waits_);
    if (retained_) {
      a->set_chunks_retained(retained_->size());
      a->set_chunks_resent(retained_->resent());
      a->set_retention_dropped_steps(retained_->dropped_steps());
    }
    if (!c_.evaluator) {
      a->set_pacing(std::string(PacingName(pacer_ ? pacer_->pacing(now) : Pacing::kNone)));
      a->set_credit_pauses(pacer_ ? pacer_->pauses() : 0);
      a->set_credit_wait_s(pacer_ ? pacer_->wait_s(now) : 0.0);
      a->set_agent_steps_sent(adder_->steps_sent());
      a->set_interventions(loop_->interventions());
      a->set_intervention_steps(loop_->intervention_steps());
    }
    if (seat_) {
      a->set_pilotable(true);
      a->set_intervention_steps_sent(interventions_->steps_sent());
      a->set_pilot_watchers(static_cast<uint32_t>(seat_->takeover().watchers().size()));
      a->set_pilot_holder(seat_->takeover().holder());
    }
    stats_steps0_ = loop_->env_steps();
  });
}

Result<bool> ActorProcess::MayStep() {
  if (!pacer_) return true;
  return pacer_->MayStep(
      adder_->steps_added(), adder_->steps_sent(), num_envs_, [this] { return adder_->Flush(); },
      [this] { return PublishStats(); });
}

Status ActorProcess::RunTraining() {
  auto last_wait_log = Clock::now() - std::chrono::hours(1);
  // Weights that stop coming are said once, and their return; so is a gap in
  // this process's own running (SIGSTOP, starvation), by its own thread.
  StallWatch weights(std::chrono::seconds(10), Clock::now());
  RunGapMonitor run_gaps(Name(), std::chrono::seconds(5));
  uint64_t gaps_seen = 0;
  RunGapWatch loop_gap(std::chrono::seconds(5), Clock::now());
  while (!Stopping()) {
    COL_RETURN_IF_ERROR(PollControl());
    COL_ASSIGN_OR_RETURN(const bool new_weights, PollWeights());
    const auto now = Clock::now();
    if (const uint64_t gaps = run_gaps.gaps(); loop_gap.Tick(now) || gaps != gaps_seen) {
      // This process did not run, or this loop was held up (a write blocked on a
      // dead replay): that was not the learner's silence.
      gaps_seen = gaps;
      weights.Reset(now);
    }
    if (!actor_->has_weights()) {
      weights.Reset(now);
    } else if (new_weights) {
      if (const auto missing = weights.Arrived(now)) {
        spdlog::info("weights from col-learner again after {:.1f} s (version {})",
                     ToSeconds(*missing), actor_->policy_version());
      }
    } else if (weights.StalledNow(now)) {
      spdlog::warn(
          "no new weights from col-learner for {:.0f} s (acting with version {}): waiting for a "
          "stopped, cut-off or finished learner, or one without batches; stepping on",
          ToSeconds(weights.missing_for(now)), actor_->policy_version());
    }
    if (seat_) COL_RETURN_IF_ERROR(seat_->Poll());
    const bool no_replay = !replay_->connected();
    if (!actor_->has_weights() || no_replay) {
      if (ToSeconds(Clock::now() - last_wait_log) >= c_.wait_log_seconds) {
        spdlog::info("waiting for {} (domain {})",
                     !actor_->has_weights() ? "weights from col-learner on col/weights"
                                            : "col-replay to subscribe to col/transitions",
                     participant_->domain_id());
        last_wait_log = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (pacer_) pacer_->Restart();
      continue;
    }
    COL_ASSIGN_OR_RETURN(const bool may_step, MayStep());
    // Before any new chunk can go out: what a restarted replay lacks goes first.
    COL_RETURN_IF_ERROR(ResendIfDue());
    if (!may_step) continue;
    if (seat_) COL_RETURN_IF_ERROR(seat_->WaitForStep());
    Status s = loop_->StepAll();
    if (!s.ok()) spdlog::warn("transitions not delivered: {}", s.ToString());
    COL_RETURN_IF_ERROR(adder_->FlushIfDue());
    COL_RETURN_IF_ERROR(PublishStats());
    if (c_.max_env_steps > 0 && loop_->env_steps() >= c_.max_env_steps) break;
  }
  COL_RETURN_IF_ERROR(actor_->Flush());
  if (demonstrations_) {
    COL_RETURN_IF_ERROR(demonstrations_->WaitForAcknowledgments(std::chrono::seconds(5)));
  }
  // A replay killed within its lease is still matched and never acknowledges: say so,
  // but it is no error of this actor's.
  if (Status s = replay_->WaitForAcknowledgments(std::chrono::seconds(5)); !s.ok()) {
    spdlog::warn(
        "not every chunk was acknowledged by col-replay within 5 s ({}; {} readers matched); {} "
        "chunks were still kept for a replay restart",
        s.ToString(), replay_->insert_readers(), retained_ ? retained_->size() : 0);
  }
  return Status::Ok();
}

Status ActorProcess::RunEvaluator() {
  EvaluationSchedule schedule(c_.eval_every_updates, c_.eval_every_seconds, Clock::now());
  auto last_wait_log = Clock::now() - std::chrono::hours(1);
  std::vector<uint64_t> seeds;
  for (int i = 0; i < c_.eval_episodes; ++i) seeds.push_back(c_.eval_seed + i);
  while (!Stopping()) {
    COL_RETURN_IF_ERROR(PollControl());
    COL_RETURN_IF_ERROR(PollWeights().status());
    COL_RETURN_IF_ERROR(PublishStats());
    if (!actor_->has_weights()) {
      if (ToSeconds(Clock::now() - last_wait_log) >= c_.wait_log_seconds) {
        spdlog::info("evaluator waiting for weights from col-learner (domain {})",
                     participant_->domain_id());
        last_wait_log = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    if (!schedule.Due(actor_->learner_step(), Clock::now())) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    schedule.Started(actor_->learner_step(), Clock::now());
    const auto episodes = loop_->Evaluate(seeds);
    double sum = 0;
    for (const auto& e : episodes) sum += e.episode_return();
    spdlog::info("evaluation of learner step {} (version {}): mean return {:.1f} over {}",
                 actor_->learner_step(), actor_->policy_version(),
                 sum / static_cast<double>(episodes.size()), episodes.size());
  }
  return episodes_->WaitForAcknowledgments(std::chrono::seconds(5));
}

Status ActorProcess::Run() {
  COL_RETURN_IF_ERROR(Open());
  spdlog::info("{} on {} ({} envs), domain {}, profile {}", Name(), c_.env,
               c_.evaluator ? 1 : c_.num_envs, participant_->domain_id(), c_.dds.profile);
  Status s = c_.evaluator ? RunEvaluator() : RunTraining();
  spdlog::info("{} stopping after {} env steps, {} episodes", Name(), loop_->env_steps(),
               loop_->episodes());
  if (adder_) {
    spdlog::info(
        "{} sent {} steps to the agent buffer and {} pilot steps to the expert buffer ({} "
        "interventions, {} pilot steps taken)",
        Name(), adder_->steps_sent(), interventions_ ? interventions_->steps_sent() : 0,
        loop_->interventions(), loop_->intervention_steps());
  }
  if (seat_ && !seat_->latencies_ms().empty()) {
    const auto& l = seat_->latencies_ms();
    spdlog::info("pilot actions applied: {}, send-to-apply latency p50 {:.2f} ms, p99 {:.2f} ms",
                 l.size(), Percentile(l, 0.5), Percentile(l, 0.99));
  }
  return s;
}

}  // namespace

Status RunActor(const ActorServiceConfig& config, const std::atomic<bool>& stop) {
  if (config.num_envs < 1) return InvalidArgument("num_envs: must be >= 1");
  COL_RETURN_IF_ERROR(ValidateNoiseConfig(config.noise));
  if (config.eval_episodes < 1) return InvalidArgument("eval_episodes: must be >= 1");
  if (config.stats_seconds <= 0) return InvalidArgument("stats_seconds: must be positive");
  if (config.interventions.segment_steps < 1) {
    return InvalidArgument("interventions.segment_steps: must be >= 1");
  }
  ActorProcess p(config, stop);
  return p.Run();
}

}  // namespace col::actors
