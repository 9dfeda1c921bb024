#include "replay/service/replay_service.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "envsim/demo_file.h"
#include "envsim/environment.h"
#include "idl/base/clock.h"
#include "idl/base/main_runner.h"
#include "idl/base/mutex.h"
#include "idl/base/nonce.h"
#include "idl/base/stall_watch.h"
#include "idl/dds/control.h"
#include "idl/dds/endpoints.h"
#include "idl/dds/reader.h"
#include "idl/dds/sole_writer.h"
#include "idl/dds/stats_publisher.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/credit.pb.h"
#include "replay/checkpoint.h"

namespace col::replay {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// This process's address on col/control and col/stats.
constexpr std::string_view kName = "col-replay";

// How long a peer may be silent, or this process not run, before it is said.
constexpr std::chrono::milliseconds kStallAfter{10000};

// Owns the DDS endpoints and the table; the two worker threads are std::jthread
// members declared last, so they are joined before anything they use is destroyed.
class ReplayProcess {
 public:
  ReplayProcess(const ReplayServiceConfig& config, const std::atomic<bool>& stop)
      : c_(config), stop_(stop) {}

  ~ReplayProcess() {
    RequestStop();
    workers_.clear();  // join before the endpoints go
  }

  Status Run();

 private:
  Status Setup();
  void IngestLoop();
  void ServeLoop();
  // Publishes the insert credit whenever it changes (and every 250 ms).
  void CreditLoop();
  // Adds the table's counters to a col/stats report.
  void FillStats(Stats& s) const;
  Status Checkpoint();
  bool Stopping() const { return stopping_.load() || stop_.load(); }
  void RequestStop() {
    stopping_ = true;
    ingest_done_ = true;
    if (table_) table_->Close();
  }
  // Before the stop: takes the actors' last chunks (sent on the same shutdown)
  // past the rate limiter, until none came for 500 ms (at most 5 s).
  void DrainTransitions();
  // Records the first error of a worker and stops the process.
  void Fail(const Status& s) {
    {
      MutexLock lock(&error_mu_);
      if (error_.ok()) error_ = s;
    }
    spdlog::error("{}", s.ToString());
    RequestStop();
  }

  const ReplayServiceConfig c_;
  const std::atomic<bool>& stop_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> ingest_done_{false};
  std::atomic<int64_t> last_chunk_{0};  // steady_clock ticks of the last chunk taken
  RunGapMonitor run_gaps_{"col-replay", kStallAfter / 2};
  Mutex error_mu_;
  Status error_ COL_GUARDED_BY(error_mu_);

  std::unique_ptr<ReplayTable> table_;
  std::unique_ptr<dds::Participant> participant_;
  // Each reader and writer has one user thread: ingest (transitions, demos,
  // priorities), serve (requests, batches) or the main loop (control, stats).
  std::optional<dds::Reader<TransitionChunk>> transitions_;
  std::optional<dds::Reader<Demonstration>> demonstrations_;
  std::optional<dds::Reader<PriorityUpdate>> priorities_;
  std::optional<dds::Reader<SampleRequest>> requests_;
  std::optional<dds::Reader<Control>> control_;
  std::optional<dds::Writer<SampleBatch>> batches_;
  std::optional<dds::StatsPublisher> stats_;
  std::optional<dds::Writer<InsertCredit>> credit_;  // credit thread; unset without limited inserts
  CreditLedger ledger_{c_.credit};
  // This process's nonce on col/insert_credit: a restarted replay has another.
  const uint64_t incarnation_ = NewNonce();
  std::vector<std::jthread> workers_;
};

// A checkpoint that cannot be written is a config error found at start, not a stream of
// errors an hour later: write and remove a probe file beside it.
Status ProbeWritable(const std::string& path) {
  const std::string probe = path + ".probe-" + std::to_string(::getpid());
  {
    std::ofstream f(probe, std::ios::binary | std::ios::trunc);
    f << "probe";
    f.flush();
    if (!f) {
      return InvalidArgument("--checkpoint " + path + ": cannot write there (" +
                             std::strerror(errno) + ")");
    }
  }
  std::error_code ec;
  std::filesystem::remove(probe, ec);
  return Status::Ok();
}

Status ReplayProcess::Setup() {
  // An unknown --env is a config error (exit 2), as in every col binary.
  // An external environment (col.RemoteActor's) is known by the spec its name carries.
  COL_ASSIGN_OR_RETURN(const EnvironmentSpec spec,
                       FlagValueError(envsim::EnvironmentSpecFor(c_.env)));
  COL_ASSIGN_OR_RETURN(table_, ReplayTable::Create(spec.ToProto(), c_.table));
  if (!c_.checkpoint_path.empty()) COL_RETURN_IF_ERROR(ProbeWritable(c_.checkpoint_path));
  bool restored = false;
  if (c_.restore) {
    std::error_code ec;
    if (c_.checkpoint_path.empty()) {
      return InvalidArgument("--restore needs --checkpoint PATH");
    } else if (std::filesystem::exists(c_.checkpoint_path, ec)) {
      COL_RETURN_IF_ERROR(RestoreCheckpoint(c_.checkpoint_path, table_.get()));
      const BufferSizes sizes = table_->Sizes();
      spdlog::info("restored {}: {} expert and {} agent transitions", c_.checkpoint_path,
                   sizes.expert, sizes.agent);
      restored = true;
    } else {
      spdlog::warn("--restore: {} does not exist, starting empty", c_.checkpoint_path);
    }
  }
  if (!c_.demos.empty() && !restored) {
    COL_ASSIGN_OR_RETURN(envsim::DemoFile file, envsim::ReadDemoFile(c_.demos, &spec));
    if (!file.warning.empty()) spdlog::warn("{}", file.warning);
    COL_RETURN_IF_ERROR(table_->InsertDemoEpisodes(file.episodes).WithContext(c_.demos));
    spdlog::info("loaded {} demonstration episodes ({} transitions) from {}", file.episodes.size(),
                 table_->Sizes().expert, c_.demos);
  } else if (!c_.demos.empty()) {
    spdlog::info("demonstrations come from the restored checkpoint; {} not loaded again", c_.demos);
  }

  dds::ParticipantConfig pc = c_.dds;
  pc.name = std::string(kName);
  COL_ASSIGN_OR_RETURN(participant_, dds::Participant::Create(pc));
  dds::Participant& p = *participant_;
  COL_RETURN_IF_ERROR(dds::CheckSoleWriter(
      p, dds::kSampleBatches.spec, SampleBatch(), kName,
      std::chrono::milliseconds(static_cast<int64_t>(c_.exclusive_check_seconds * 1000))));
  COL_RETURN_IF_ERROR(dds::Open(p, dds::kTransitions, &transitions_));
  COL_RETURN_IF_ERROR(dds::Open(p, dds::kDemonstrations, &demonstrations_));
  COL_RETURN_IF_ERROR(dds::Open(p, dds::kPriorities, &priorities_));
  COL_RETURN_IF_ERROR(dds::Open(p, dds::kSampleRequests, &requests_));
  COL_RETURN_IF_ERROR(dds::Open(p, dds::kControl, &control_));
  COL_RETURN_IF_ERROR(dds::Open(p, dds::kSampleBatches, &batches_));
  COL_ASSIGN_OR_RETURN(auto stats,
                       dds::StatsPublisher::Create(p, std::string(kName), c_.stats_seconds));
  stats_.emplace(std::move(stats));
  if (c_.credit_period_ms > 0) COL_RETURN_IF_ERROR(dds::Open(p, dds::kInsertCredit, &credit_));
  spdlog::info("col-replay serving env {} on DDS domain {} (selector {}, agent capacity {})",
               c_.env, participant_->domain_id(), c_.table.selector.name, c_.table.agent_capacity);
  return Status::Ok();
}

void ReplayProcess::IngestLoop() {
  // Per actor, chunks that stop coming are said once, and their return.
  std::map<uint32_t, StallWatch> chunks_from;
  uint64_t gaps_seen = run_gaps_.gaps();
  // This loop comes round every 50 ms: a longer gap was this process's, seen first here.
  RunGapWatch loop_gap(kStallAfter / 2, Clock::now());
  // Runs on past a stop request while Run drains the actors' last chunks.
  while (!ingest_done_.load()) {
    auto chunks = transitions_->WaitTake(milliseconds(50));
    if (!chunks.ok()) return Fail(chunks.status());
    const auto now = Clock::now();
    if (const uint64_t gaps = run_gaps_.gaps(); loop_gap.Tick(now) || gaps != gaps_seen) {
      // This process did not run, or this loop was held up: the actors were not silent.
      gaps_seen = gaps;
      for (auto& [actor, watch] : chunks_from) watch.Reset(now);
    }
    if (!chunks->empty()) last_chunk_ = now.time_since_epoch().count();
    for (const TransitionChunk& chunk : *chunks) {
      // Rejections are counted and logged by the table; only shutdown ends the loop.
      const Status s = table_->InsertChunk(chunk);
      if (s.code() == StatusCode::kCancelled) return;
      ledger_.Processed(chunk, Clock::now());
      StallWatch& watch = chunks_from.try_emplace(chunk.actor_id(), kStallAfter, now).first->second;
      if (const auto missing = watch.Arrived(now)) {
        spdlog::info("chunks from actor {} again after {:.1f} s", chunk.actor_id(),
                     ToSeconds(*missing));
      }
    }
    if (!Stopping()) {
      for (auto& [actor, watch] : chunks_from) {
        if (!watch.StalledNow(now)) continue;
        const ReplayTable::Credit credit = table_->InsertCredit();
        spdlog::warn(
            "no chunk from actor {} for {:.0f} s (the rate limiter admits {} more transitions "
            "now; {} transition writers matched): the actor is stopped, cut off or finished, or "
            "waits for credit that the learner's sampling frees",
            actor, ToSeconds(watch.missing_for(now)),
            credit.unlimited ? std::string("any number of") : std::to_string(credit.steps),
            transitions_->matched_writers());
      }
    }
    auto demos = demonstrations_->Take();
    if (!demos.ok()) return Fail(demos.status());
    for (const Demonstration& demo : *demos) {
      const Status s = table_->InsertDemonstration(demo);
      if (s.ok()) {
        spdlog::info("demonstration from '{}' added: {} transitions", demo.source(),
                     demo.episode().num_steps());
      }
    }
    auto updates = priorities_->Take();
    if (!updates.ok()) return Fail(updates.status());
    for (const PriorityUpdate& u : *updates) (void)table_->UpdatePriorities(u);
  }
}

void ReplayProcess::ServeLoop() {
  SampleBatch reply;
  // Armed by the first request: before it the learner may not have started.
  std::optional<StallWatch> requests_from;
  uint64_t gaps_seen = run_gaps_.gaps();
  // Answering a request may take its timeout; a gap longer than that was not the learner's.
  RunGapWatch loop_gap(kStallAfter / 2, Clock::now());
  while (!Stopping()) {
    auto requests = requests_->WaitTake(milliseconds(50));
    if (!requests.ok()) return Fail(requests.status());
    const auto now = Clock::now();
    if (requests_from) {
      if (const uint64_t gaps = run_gaps_.gaps(); loop_gap.Tick(now) || gaps != gaps_seen) {
        gaps_seen = gaps;
        requests_from->Reset(now);
      } else if (!requests->empty()) {
        if (const auto missing = requests_from->Arrived(now)) {
          spdlog::info("sample requests from col-learner again after {:.1f} s",
                       ToSeconds(*missing));
        }
      } else if (requests_from->StalledNow(now)) {
        spdlog::warn(
            "no sample request from col-learner for {:.0f} s ({} batches served): waiting "
            "for a stopped, cut-off or finished learner",
            ToSeconds(requests_from->missing_for(now)), table_->Stats().batches_served());
      }
    } else if (!requests->empty()) {
      requests_from.emplace(kStallAfter, now);
      (void)loop_gap.Tick(now);
    }
    for (SampleRequest& request : *requests) {
      if (Stopping()) return;
      request.set_timeout_ms(std::min(request.timeout_ms(), c_.max_request_timeout_ms));
      table_->Answer(request, &reply);
      if (Status s = batches_->Write(reply); !s.ok()) {
        spdlog::warn("sample batch for learner {} request {} not sent: {}", request.learner_id(),
                     request.request_id(), s.ToString());
      }
    }
  }
}

void ReplayProcess::CreditLoop() {
  const auto period = milliseconds(c_.credit_period_ms);
  const auto heartbeat = milliseconds(250);
  InsertCredit last;
  auto last_sent = Clock::now() - heartbeat;
  uint64_t sequence = 0;
  EveryPeriod log_every(std::chrono::seconds(60));
  while (!Stopping()) {
    const auto now = Clock::now();
    InsertCredit m = ledger_.Grant(table_->InsertCredit(), now, transitions_->matched_writers(),
                                   table_->Horizons());
    m.set_replay_incarnation(incarnation_);
    if (now - last_sent >= heartbeat || m.SerializeAsString() != last.SerializeAsString()) {
      last = m;
      last_sent = now;
      m.set_sequence(++sequence);
      m.set_wall_time(UnixSeconds());
      if (Status s = credit_->Write(m); !s.ok() && log_every.ShouldLog("credit")) {
        spdlog::warn("insert credit not sent: {}", s.ToString());
      }
    }
    if (const auto took = Clock::now() - now; took > milliseconds(100)) {
      spdlog::debug("insert credit {} took {:.0f} ms to compute and send", sequence,
                    std::chrono::duration<double, std::milli>(took).count());
    }
    std::this_thread::sleep_for(period);
  }
}

void ReplayProcess::FillStats(Stats& s) const {
  *s.mutable_replay() = table_->Stats();
  // DDS-level rejections (malformed payloads) join the table's own reasons.
  for (const auto& [reason, n] : transitions_->rejected().ToMap()) {
    (*s.mutable_replay()->mutable_rejected())["dds_" + reason] += n;
  }
}

Status ReplayProcess::Checkpoint() {
  if (c_.checkpoint_path.empty()) return Status::Ok();
  const auto start = Clock::now();
  const ReplayCheckpoint checkpoint = table_->ToCheckpoint();
  COL_RETURN_IF_ERROR(WriteCheckpoint(checkpoint, c_.checkpoint_path));
  // Written, fsynced and renamed: the actors may forget what it holds.
  table_->MarkDurable(checkpoint);
  spdlog::info("checkpoint {} written in {:.2f} s", c_.checkpoint_path,
               std::chrono::duration<double>(Clock::now() - start).count());
  return Status::Ok();
}

void ReplayProcess::DrainTransitions() {
  if (ingest_done_.load()) return;  // a worker failed
  table_->AdmitAllInserts();
  const auto start = Clock::now();
  last_chunk_ = start.time_since_epoch().count();
  while (Clock::now() - start < std::chrono::seconds(5) &&
         Clock::now() - Clock::time_point(Clock::duration(last_chunk_.load())) <
             milliseconds(500)) {
    std::this_thread::sleep_for(milliseconds(20));
  }
}

Status ReplayProcess::Run() {
  COL_RETURN_IF_ERROR(Setup());
  workers_.emplace_back([this] { IngestLoop(); });
  workers_.emplace_back([this] { ServeLoop(); });
  if (credit_) workers_.emplace_back([this] { CreditLoop(); });
  // The table computes its own rates; the interval is not needed here.
  const auto fill = [this](Stats& s, double) { FillStats(s); };
  auto last_checkpoint = Clock::now();
  Status status;
  while (!Stopping()) {
    auto commands = control_->WaitTakeReceived(milliseconds(100));
    if (!commands.ok()) {
      status = commands.status();
      break;
    }
    for (const auto& k : *commands) {
      if (dds::IsShutdownFor(k, kName, c_.dds.control_from)) {
        spdlog::info("shutdown requested by '{}'", k.message.sender());
        stopping_ = true;
      }
    }
    const auto now = Clock::now();
    if (Status s = stats_->MaybePublish(fill, now); !s.ok()) {
      spdlog::warn("stats not sent: {}", s.ToString());
    }
    if (c_.checkpoint_seconds > 0 &&
        std::chrono::duration<double>(now - last_checkpoint).count() >= c_.checkpoint_seconds) {
      last_checkpoint = now;
      if (Status s = Checkpoint(); !s.ok()) spdlog::error("periodic {}", s.ToString());
    }
  }
  DrainTransitions();
  RequestStop();
  workers_.clear();
  {
    MutexLock lock(&error_mu_);
    if (status.ok()) status = error_;
  }
  if (Status s = stats_->Publish(fill); !s.ok()) {
    spdlog::warn("final stats not sent: {}", s.ToString());
  }
  // The final checkpoint is written even after a worker failed: the data is good.
  if (Status s = Checkpoint(); !s.ok()) return s;
  const ReplayStats st = table_->Stats();
  spdlog::info("col-replay stopped: {} inserts, {} batches served, {} rejected chunks",
               st.inserts_total(), st.batches_served(), [&] {
                 uint64_t n = 0;
                 for (const auto& [reason, count] : st.rejected()) n += count;
                 return n;
               }());
  return status;
}

}  // namespace

Status RunReplayService(const ReplayServiceConfig& config, const std::atomic<bool>& stop) {
  if (config.stats_seconds <= 0) return InvalidArgument("stats_seconds: must be positive");
  if (config.checkpoint_seconds < 0) return InvalidArgument("checkpoint_seconds: must be >= 0");
  ReplayProcess process(config, stop);
  return process.Run();
}

}  // namespace col::replay
