// ReplayTable: CoL's replay in one process - the permanent expert buffer, the
// FIFO agent buffer, one selector that builds batches from them, and a rate
// limiter between actors and learner. Every input is validated; a bad chunk is
// rejected whole and counted by reason, and accepted data is never lost to it.
//
// A ReplayTable is safe for concurrent use: every method may be called from any
// thread. One mutex guards all state; Sample and InsertChunk may block on the
// rate limiter (condition variables with a deadline, never busy-waiting) and
// Close wakes every waiter.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "idl/base/log.h"
#include "idl/base/mutex.h"
#include "idl/base/status.h"
#include "idl/core/batch.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/demos.pb.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/spec.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
#include "replay/agent_buffer.h"
#include "replay/duplicate_filter.h"
#include "replay/expert_buffer.h"
#include "replay/rate_limiter.h"
#include "replay/selectors/registry.h"
#include "replay/sequence_horizons.h"

namespace col::replay {

struct ReplayTableConfig {
  // Agent buffer (FIFO) capacity in transitions (paper: 5e5).
  int64_t agent_capacity = 500000;
  // How batches are drawn.
  SelectorConfig selector;
  // Learner/actor throttling (Reverb semantics, see rate_limiter.h).
  RateLimiterConfig rate_limiter;
  // Largest num_steps accepted in one TransitionChunk.
  uint32_t max_chunk_steps = 4096;
  // Largest num_steps accepted in one demonstrated episode.
  uint32_t max_demo_steps = 100000;
  // What the filter of re-sent chunks remembers (reason `duplicate`).
  DuplicateFilterConfig duplicates;
  // Largest batch a Sample may ask for.
  int max_batch_size = 65536;
  // Seed of the sampling RNG.
  uint64_t seed = 1;
};

// Actor id stored with demonstration rows.
inline constexpr uint32_t kDemoActorId = 0xffffffffu;

// Wait without a deadline.
inline constexpr std::chrono::milliseconds kWaitForever = std::chrono::milliseconds::max();

class ReplayTable {
 public:
  // InvalidArgument for a bad env spec (name, dims) or config field.
  static Result<std::unique_ptr<ReplayTable>> Create(const EnvSpec& env,
                                                     const ReplayTableConfig& config);
  ~ReplayTable();
  ReplayTable(const ReplayTable&) = delete;
  ReplayTable& operator=(const ReplayTable&) = delete;

  // Adds a chunk of an actor's experience to the agent buffer. InvalidArgument
  // (counted by reason) when the chunk fails validation or repeats steps already
  // accepted (reason `duplicate`, see duplicate_filter.h); DeadlineExceeded when
  // the rate limiter held it longer than `timeout` (never, by default config);
  // Cancelled after Close.
  Status InsertChunk(const TransitionChunk& chunk,
                     std::chrono::milliseconds timeout = kWaitForever);

  // Adds demonstrations to the expert buffer (never evicted, not rate limited).
  // All episodes are validated first; if any fails nothing is added and the
  // error names the episode and field.
  Status InsertDemoEpisodes(const std::vector<DemoEpisode>& episodes);
  // A demonstration or intervention at run time; rejected and counted like a chunk.
  Status InsertDemonstration(const Demonstration& demo);

  // Draws a batch. expert_only draws from the expert buffer only (pre-training)
  // and bypasses the rate limiter. Waits up to `timeout` for the rate limiter
  // and the selector (e.g. an empty agent buffer); DeadlineExceeded says why.
  // InvalidArgument for batch_size outside 1..max_batch_size. The queue
  // selector's agent batches also carry each row's actor and episode.
  Result<Batch> Sample(int batch_size, bool expert_only, std::chrono::milliseconds timeout);
  // Same, reusing `out`'s allocations.
  Status Sample(int batch_size, bool expert_only, std::chrono::milliseconds timeout, Batch* out);

  // Answers a learner's SampleRequest (what the DDS service does per request):
  // echoes learner_id and request_id, fills the batch and the replay totals, or
  // sets `error` (and leaves the arrays empty) when no batch could be made.
  // batch_size 0 or a timeout_ms of 0 are answered at once.
  void Answer(const SampleRequest& request, SampleBatch* out);

  // Sets priorities of sampled items by id (prioritized selector; others ignore
  // them). Ids no longer stored are skipped and counted as stale.
  // InvalidArgument (counted) for mismatched lengths or a negative / non-finite
  // priority, and then nothing is applied.
  Status UpdatePriorities(std::span<const uint64_t> item_ids, std::span<const float> priorities);
  Status UpdatePriorities(const PriorityUpdate& update);

  // Counters and sizes. inserts_per_s / samples_per_s are over the interval
  // since the previous Stats call (or since creation).
  ReplayStats Stats();

  // Inserts no longer wait on the rate limiter (they are still counted): the
  // replay's shutdown takes the actors' last chunks, which the limiter would hold
  // back for samples no learner will draw any more.
  void AdmitAllInserts();

  // Wakes every waiter; later inserts and samples return Cancelled.
  void Close();

  // The whole state, for checkpoint.h. Holds the lock while copying.
  ReplayCheckpoint ToCheckpoint() const;
  // Replaces the whole state with a checkpoint's. FailedPrecondition when its env
  // differs; DataLoss when its blocks are inconsistent. On error nothing changes.
  // A smaller agent_capacity than the checkpoint's keeps the newest items.
  Status Restore(const ReplayCheckpoint& checkpoint);

  // A checkpoint made by ToCheckpoint is durable now (written and renamed): its
  // chunk-sequence horizons become the durable ones the insert credit carries.
  void MarkDurable(const ReplayCheckpoint& checkpoint);
  // Per actor, how far its newest incarnation's chunks have been taken and are
  // durable (SequenceHorizons::Newest).
  std::vector<StreamHorizon> Horizons() const;

  // Reseeds the sampling RNG.
  void Seed(uint64_t seed);

  const EnvSpec& env() const { return env_; }
  const ReplayTableConfig& config() const { return config_; }
  BufferSizes Sizes() const;
  // Calls blocked on the rate limiter or selector right now.
  struct Waiters {
    int samplers = 0;
    int inserters = 0;
  };
  Waiters Waiting() const;
  // Total seconds InsertChunk calls waited on the rate limiter.
  double InsertWaitSeconds() const;
  // What the rate limiter admits now without blocking (RateLimiter::InsertCredit);
  // the replay service shares it out to the actors.
  struct Credit {
    bool unlimited = true;  // inserts never block: steps and capacity are 0
    int64_t steps = 0;      // agent transitions admitted now
    int64_t capacity = 0;   // the most credit there can be (>= steps)
  };
  Credit InsertCredit() const;

 private:
  ReplayTable(const EnvSpec& env, const ReplayTableConfig& config,
              std::unique_ptr<Selector> selector);

  // Counts a rejected input and logs it once per reason and period.
  void CountRejection(const std::string& reason, const Status& status) COL_EXCLUDES(mu_);
  // The logging half of CountRejection.
  void LogRejection(const std::string& reason, const Status& status) COL_EXCLUDES(mu_);
  // Waits on `cv` (through `lock`, which holds mu_) until `ready()` is ok or the
  // table is closed, up to `timeout`. Returns the last readiness status (not ok on
  // timeout), counts the caller in *waiters meanwhile and adds the time waited to
  // *waited_s.
  template <typename Ready>
  Status WaitLocked(MutexLock& lock, std::condition_variable& cv, std::chrono::milliseconds timeout,
                    Ready ready, int* waiters, double* waited_s) COL_REQUIRES(mu_);
  // Ok when a batch can be drawn now, else the reason.
  Status CanSampleLocked(int batch_size, bool expert_only) const COL_REQUIRES(mu_);
  // Appends demonstration rows. REQUIRES: episode validated.
  void AppendDemoLocked(const DemoEpisode& episode) COL_REQUIRES(mu_);
  // Every stored item in buffer order.
  std::vector<ItemRef> ItemsLocked() const COL_REQUIRES(mu_);

  const EnvSpec env_;
  const ReplayTableConfig config_;
  EveryPeriod log_every_;

  mutable Mutex mu_;
  std::condition_variable can_sample_;  // signalled on inserts and Close
  std::condition_variable can_insert_;  // signalled on samples and Close
  bool closed_ COL_GUARDED_BY(mu_) = false;
  bool admit_all_ COL_GUARDED_BY(mu_) = false;
  int sample_waiters_ COL_GUARDED_BY(mu_) = 0;
  int insert_waiters_ COL_GUARDED_BY(mu_) = 0;
  std::unique_ptr<ExpertBuffer> expert_ COL_GUARDED_BY(mu_);
  std::unique_ptr<AgentBuffer> agent_ COL_GUARDED_BY(mu_);
  std::unique_ptr<Selector> selector_ COL_GUARDED_BY(mu_);
  RateLimiter limiter_ COL_GUARDED_BY(mu_);
  Rng rng_ COL_GUARDED_BY(mu_);
  std::vector<Selection> selection_ COL_GUARDED_BY(mu_);  // reused per batch
  uint64_t next_item_id_ COL_GUARDED_BY(mu_) = 1;
  uint64_t next_demo_episode_ COL_GUARDED_BY(mu_) = 0;
  DuplicateFilter duplicates_ COL_GUARDED_BY(mu_);
  SequenceHorizons horizons_ COL_GUARDED_BY(mu_);

  // Counters.
  uint64_t inserts_total_ COL_GUARDED_BY(mu_) = 0;  // agent transitions accepted
  uint64_t expert_inserts_runtime_ COL_GUARDED_BY(mu_) = 0;
  uint64_t samples_total_ COL_GUARDED_BY(mu_) = 0;
  uint64_t batches_served_ COL_GUARDED_BY(mu_) = 0;
  uint64_t stale_priority_updates_ COL_GUARDED_BY(mu_) = 0;
  uint64_t sequence_gaps_ COL_GUARDED_BY(mu_) = 0;
  // Evictions counted by a restored checkpoint.
  uint64_t evicted_before_restore_ COL_GUARDED_BY(mu_) = 0;
  // Samplers' waits (ReplayStats.rate_limiter_wait_s).
  double wait_s_ COL_GUARDED_BY(mu_) = 0.0;
  // Inserters' waits (InsertWaitSeconds).
  double insert_wait_s_ COL_GUARDED_BY(mu_) = 0.0;
  std::map<std::string, uint64_t> rejected_ COL_GUARDED_BY(mu_);
  // Stats() rate window.
  std::chrono::steady_clock::time_point last_stats_time_ COL_GUARDED_BY(mu_);
  uint64_t last_stats_inserts_ COL_GUARDED_BY(mu_) = 0;
  uint64_t last_stats_samples_ COL_GUARDED_BY(mu_) = 0;
};

}  // namespace col::replay
