#include "replay/table.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <climits>
#include <cmath>

#include "replay/validation.h"

namespace col::replay {

namespace {

using Clock = std::chrono::steady_clock;

Status CheckEnvSpec(const EnvSpec& env) {
  if (env.name().empty()) return InvalidArgument("replay: env spec has no name");
  if (env.obs_dim() == 0 || env.obs_dim() > 4096) {
    return InvalidArgument("replay: env " + env.name() + " obs_dim " +
                           std::to_string(env.obs_dim()) + " is outside 1..4096");
  }
  if (env.action_dim() == 0 || env.action_dim() > 256) {
    return InvalidArgument("replay: env " + env.name() + " action_dim " +
                           std::to_string(env.action_dim()) + " is outside 1..256");
  }
  return Status::Ok();
}

RowSource ChunkSource(const TransitionChunk& c) {
  RowSource src;
  src.num_rows = c.num_steps();
  src.obs = c.obs().data();
  src.action = c.action().data();
  src.reward = c.reward().data();
  src.next_obs = c.next_obs().data();
  src.terminal = c.terminal().data();
  src.truncated = c.truncated().data();
  src.policy_versions = c.step_policy_version_size() ? c.step_policy_version().data() : nullptr;
  src.policy_version = c.policy_version();
  src.actor_id = c.actor_id();
  src.episode_id = c.episode_id();
  return src;
}

}  // namespace

Result<std::unique_ptr<ReplayTable>> ReplayTable::Create(const EnvSpec& env,
                                                         const ReplayTableConfig& config) {
  COL_RETURN_IF_ERROR(CheckEnvSpec(env));
  if (config.agent_capacity <= 0) {
    return InvalidArgument("replay: agent_capacity " + std::to_string(config.agent_capacity) +
                           " must be positive");
  }
  if (config.max_chunk_steps == 0 || config.max_demo_steps == 0 || config.max_batch_size <= 0) {
    return InvalidArgument(
        "replay: max_chunk_steps, max_demo_steps, max_batch_size must be positive");
  }
  COL_RETURN_IF_ERROR(ValidateRateLimiterConfig(config.rate_limiter));
  COL_ASSIGN_OR_RETURN(auto selector, MakeSelector(config.selector));
  return std::unique_ptr<ReplayTable>(new ReplayTable(env, config, std::move(selector)));
}

ReplayTable::ReplayTable(const EnvSpec& env, const ReplayTableConfig& config,
                         std::unique_ptr<Selector> selector)
    : env_(env),
      config_(config),
      log_every_(std::chrono::seconds(10)),
      expert_(std::make_unique<ExpertBuffer>(env.obs_dim(), env.action_dim())),
      agent_(std::make_unique<AgentBuffer>(env.obs_dim(), env.action_dim(), config.agent_capacity)),
      selector_(std::move(selector)),
      limiter_(config.rate_limiter),
      rng_(config.seed),
      duplicates_(config.duplicates),
      horizons_({.max_streams = config.duplicates.max_streams}),
      last_stats_time_(Clock::now()) {}

ReplayTable::~ReplayTable() { Close(); }

template <typename Ready>
Status ReplayTable::WaitLocked(MutexLock& lock, std::condition_variable& cv,
                               std::chrono::milliseconds timeout, Ready ready, int* waiters,
                               double* waited_s) {
  Status st = ready();
  if (st.ok() || closed_ || timeout.count() <= 0) return st;
  const auto start = Clock::now();
  auto pred = [&]() COL_REQUIRES(mu_) {
    st = ready();
    return st.ok() || closed_;
  };
  ++*waiters;
  if (timeout == kWaitForever) {
    lock.Wait(cv, pred);
  } else {
    lock.WaitUntil(cv, start + timeout, pred);
  }
  --*waiters;
  *waited_s += std::chrono::duration<double>(Clock::now() - start).count();
  return st;
}

void ReplayTable::AdmitAllInserts() {
  {
    MutexLock lock(&mu_);
    admit_all_ = true;
  }
  can_insert_.notify_all();
}

void ReplayTable::Close() {
  {
    MutexLock lock(&mu_);
    closed_ = true;
  }
  can_sample_.notify_all();
  can_insert_.notify_all();
}

void ReplayTable::Seed(uint64_t seed) {
  MutexLock lock(&mu_);
  rng_.seed(seed);
}

ReplayTable::Waiters ReplayTable::Waiting() const {
  MutexLock lock(&mu_);
  return {sample_waiters_, insert_waiters_};
}

double ReplayTable::InsertWaitSeconds() const {
  MutexLock lock(&mu_);
  return insert_wait_s_;
}

ReplayTable::Credit ReplayTable::InsertCredit() const {
  MutexLock lock(&mu_);
  const std::optional<int64_t> steps = limiter_.InsertCredit();
  if (!steps) return {};
  return {.unlimited = false,
          .steps = *steps,
          .capacity = std::max(*steps, limiter_.CreditCapacity().value_or(0))};
}

BufferSizes ReplayTable::Sizes() const {
  MutexLock lock(&mu_);
  return {expert_->size(), agent_->size()};
}

void ReplayTable::CountRejection(const std::string& reason, const Status& status) {
  {
    MutexLock lock(&mu_);
    ++rejected_[reason];
  }
  LogRejection(reason, status);
}

void ReplayTable::LogRejection(const std::string& reason, const Status& status) {
  uint64_t suppressed = 0;
  if (log_every_.ShouldLog(reason, &suppressed)) {
    spdlog::warn("replay rejected input ({}): {} [{} more of this kind not logged]", reason,
                 status.message(), suppressed);
  }
}

Status ReplayTable::InsertChunk(const TransitionChunk& chunk, std::chrono::milliseconds timeout) {
  std::string reason;
  // Validation reads only the chunk and the immutable env: no lock needed. A
  // queue holds a Gaussian policy's samples, unclipped by design (validation.h).
  const float action_tolerance =
      config_.selector.name == "queue" ? kPolicySampleTolerance : kClippedActionTolerance;
  if (Status st = ValidateChunk(env_, chunk, config_.max_chunk_steps, action_tolerance, &reason);
      !st.ok()) {
    CountRejection(reason, st);
    {
      // Taken off the wire all the same: sending it again would not help.
      MutexLock lock(&mu_);
      sequence_gaps_ += horizons_.Taken(chunk.actor_id(), chunk.incarnation(), chunk.sequence());
    }
    return st;
  }
  const auto n = static_cast<int64_t>(chunk.num_steps());
  {
    MutexLock lock(&mu_);
    if (limiter_.CanBlockInserts()) {
      Status st = WaitLocked(
          lock, can_insert_, timeout,
          [&]() COL_REQUIRES(mu_) { return admit_all_ ? Status::Ok() : limiter_.CheckInsert(n); },
          &insert_waiters_, &insert_wait_s_);
      if (closed_) return Cancelled("replay is closed");
      if (!st.ok()) return DeadlineExceeded(st.message());
    } else if (closed_) {
      return Cancelled("replay is closed");
    }
    // Checked after the wait, under the same lock as the append: two copies of a
    // chunk held by the limiter cannot both pass.
    sequence_gaps_ += horizons_.Taken(chunk.actor_id(), chunk.incarnation(), chunk.sequence());
    if (Status dup = duplicates_.Check(chunk); !dup.ok()) {
      ++rejected_["duplicate"];
      lock.Unlock();
      LogRejection("duplicate", dup);
      return dup;
    }
    duplicates_.Accept(chunk);
    const uint64_t first_id = next_item_id_;
    next_item_id_ += static_cast<uint64_t>(n);
    const AgentBuffer::Appended a = agent_->Append(ChunkSource(chunk), first_id);
    const int64_t written = n - a.skipped;
    const int64_t cap = agent_->capacity();
    for (int64_t i = 0; i < written; ++i) {
      selector_->Inserted(BUFFER_AGENT, (a.first_slot + i) % cap,
                          first_id + static_cast<uint64_t>(a.skipped + i));
    }
    limiter_.Inserted(n);
    inserts_total_ += static_cast<uint64_t>(n);
  }
  can_sample_.notify_all();
  return Status::Ok();
}

void ReplayTable::AppendDemoLocked(const DemoEpisode& e) {
  RowSource src;
  src.num_rows = e.num_steps();
  src.obs = e.obs().data();
  src.action = e.action().data();
  src.reward = e.reward().data();
  src.next_obs = e.next_obs().data();
  src.terminal = e.terminal().data();
  src.truncated = e.truncated().data();
  src.actor_id = kDemoActorId;
  src.episode_id = next_demo_episode_++;
  const uint64_t first_id = next_item_id_;
  next_item_id_ += e.num_steps();
  const int64_t slot = expert_->Append(src, first_id);
  for (int64_t i = 0; i < src.num_rows; ++i) {
    selector_->Inserted(BUFFER_EXPERT, slot + i, first_id + static_cast<uint64_t>(i));
  }
}

Status ReplayTable::InsertDemoEpisodes(const std::vector<DemoEpisode>& episodes) {
  for (size_t i = 0; i < episodes.size(); ++i) {
    std::string reason;
    Status st = ValidateDemoEpisode(env_, episodes[i], config_.max_demo_steps, &reason);
    if (!st.ok()) {
      CountRejection(reason, st);
      return st.WithContext("demonstration episode " + std::to_string(i) + " of " +
                            std::to_string(episodes.size()) + " (none loaded)");
    }
  }
  {
    MutexLock lock(&mu_);
    if (closed_) return Cancelled("replay is closed");
    for (const DemoEpisode& e : episodes) AppendDemoLocked(e);
  }
  can_sample_.notify_all();
  return Status::Ok();
}

Status ReplayTable::InsertDemonstration(const Demonstration& demo) {
  std::string reason;
  if (Status st = ValidateDemonstration(env_, demo, config_.max_demo_steps, &reason); !st.ok()) {
    CountRejection(reason, st);
    return st;
  }
  {
    MutexLock lock(&mu_);
    if (closed_) return Cancelled("replay is closed");
    AppendDemoLocked(demo.episode());
    expert_inserts_runtime_ += demo.episode().num_steps();
  }
  can_sample_.notify_all();
  return Status::Ok();
}

Status ReplayTable::CanSampleLocked(int batch_size, bool expert_only) const {
  if (!expert_only) COL_RETURN_IF_ERROR(limiter_.CheckSample(batch_size));
  return selector_->CheckReady(batch_size, expert_only, {expert_->size(), agent_->size()});
}

Result<Batch> ReplayTable::Sample(int batch_size, bool expert_only,
                                  std::chrono::milliseconds timeout) {
  Batch batch;
  COL_RETURN_IF_ERROR(Sample(batch_size, expert_only, timeout, &batch));
  return batch;
}

Status ReplayTable::Sample(int batch_size, bool expert_only, std::chrono::milliseconds timeout,
                           Batch* out) {
  if (batch_size <= 0 || batch_size > config_.max_batch_size) {
    return InvalidArgument("replay: batch_size " + std::to_string(batch_size) + " is outside 1.." +
                           std::to_string(config_.max_batch_size));
  }
  bool wake_inserters = false;
  {
    MutexLock lock(&mu_);
    // The limiter's bounds are fixed at construction, but it is read under mu_ like the rest.
    if (!expert_only) COL_RETURN_IF_ERROR(limiter_.CheckBatchFits(batch_size));
    Status st = WaitLocked(
        lock, can_sample_, timeout,
        [&]() COL_REQUIRES(mu_) { return CanSampleLocked(batch_size, expert_only); },
        &sample_waiters_, &wait_s_);
    if (closed_) return Cancelled("replay is closed");
    if (!st.ok()) {
      return DeadlineExceeded("no batch of " + std::to_string(batch_size) + " within " +
                              std::to_string(timeout.count()) + " ms: " + st.message());
    }
    const BufferSizes sizes{expert_->size(), agent_->size()};
    selector_->Select(batch_size, expert_only, sizes, rng_, &selection_);
    out->Resize(batch_size, static_cast<int>(env_.obs_dim()), static_cast<int>(env_.action_dim()));
    constexpr int kAhead = 8;  // rows prefetched ahead of the copy
    auto storage_of = [&](const Selection& s) COL_REQUIRES(mu_) -> const TransitionStorage& {
      return s.buffer == BUFFER_EXPERT ? expert_->storage() : agent_->storage();
    };
    for (int i = 0; i < std::min(kAhead, batch_size); ++i) {
      storage_of(selection_[static_cast<size_t>(i)])
          .Prefetch(selection_[static_cast<size_t>(i)].slot);
    }
    for (int i = 0; i < batch_size; ++i) {
      if (i + kAhead < batch_size) {
        const Selection& ahead = selection_[static_cast<size_t>(i + kAhead)];
        storage_of(ahead).Prefetch(ahead.slot);
      }
      const Selection& s = selection_[static_cast<size_t>(i)];
      const TransitionStorage& storage =
          s.buffer == BUFFER_EXPERT ? expert_->storage() : agent_->storage();
      storage.CopyToBatch(s.slot, i, out);
      out->buffer[static_cast<size_t>(i)] = s.buffer;
      out->probability[static_cast<size_t>(i)] = s.probability;
      out->weight[static_cast<size_t>(i)] = s.weight;
    }
    if (!expert_only && selector_->name() == "queue") {
      // On-policy batches carry their episodes (the rows' storage is the agent buffer's).
      out->actor_id.resize(static_cast<size_t>(batch_size));
      out->episode_id.resize(static_cast<size_t>(batch_size));
      for (int i = 0; i < batch_size; ++i) {
        const int64_t slot = selection_[static_cast<size_t>(i)].slot;
        out->actor_id[static_cast<size_t>(i)] = agent_->storage().actor_id(slot);
        out->episode_id[static_cast<size_t>(i)] = agent_->storage().episode_id(slot);
      }
    }
    if (!expert_only) limiter_.Sampled(batch_size);
    samples_total_ += static_cast<uint64_t>(batch_size);
    ++batches_served_;
    wake_inserters = limiter_.CanBlockInserts();
  }
  if (wake_inserters) can_insert_.notify_all();
  return Status::Ok();
}

void ReplayTable::Answer(const SampleRequest& request, SampleBatch* out) {
  out->Clear();
  out->set_learner_id(request.learner_id());
  out->set_request_id(request.request_id());
  Batch batch;
  const Status st = Sample(
      static_cast<int>(std::min<uint32_t>(request.batch_size(), static_cast<uint32_t>(INT32_MAX))),
      request.expert_only(), std::chrono::milliseconds(request.timeout_ms()), &batch);
  if (!st.ok()) {
    out->set_error(st.ToString());
  } else {
    BatchToProto(batch, out);
  }
  MutexLock lock(&mu_);
  out->set_expert_size(static_cast<uint64_t>(expert_->size()));
  out->set_agent_size(static_cast<uint64_t>(agent_->size()));
  out->set_inserts_total(inserts_total_);
}

Status ReplayTable::UpdatePriorities(std::span<const uint64_t> ids,
                                     std::span<const float> priorities) {
  if (ids.size() != priorities.size()) {
    Status st = InvalidArgument("priority update: " + std::to_string(ids.size()) + " ids but " +
                                std::to_string(priorities.size()) + " priorities");
    CountRejection("priority_length", st);
    return st;
  }
  for (size_t i = 0; i < priorities.size(); ++i) {
    if (!std::isfinite(priorities[i]) || priorities[i] < 0.0f) {
      Status st = InvalidArgument("priority update: priority " + std::to_string(i) + " of item " +
                                  std::to_string(ids[i]) + " is " + std::to_string(priorities[i]) +
                                  ", must be finite and >= 0");
      CountRejection("priority_value", st);
      return st;
    }
  }
  MutexLock lock(&mu_);
  for (size_t i = 0; i < ids.size(); ++i) {
    if (auto slot = agent_->Find(ids[i])) {
      selector_->UpdatePriority(BUFFER_AGENT, *slot, priorities[i]);
    } else if (auto eslot = expert_->Find(ids[i])) {
      selector_->UpdatePriority(BUFFER_EXPERT, *eslot, priorities[i]);
    } else {
      ++stale_priority_updates_;
    }
  }
  return Status::Ok();
}

Status ReplayTable::UpdatePriorities(const PriorityUpdate& u) {
  return UpdatePriorities(std::span<const uint64_t>(u.item_id().data(), u.item_id().size()),
                          std::span<const float>(u.priority().data(), u.priority().size()));
}

ReplayStats ReplayTable::Stats() {
  MutexLock lock(&mu_);
  ReplayStats s;
  s.set_expert_size(static_cast<uint64_t>(expert_->size()));
  s.set_agent_size(static_cast<uint64_t>(agent_->size()));
  s.set_agent_capacity(static_cast<uint64_t>(agent_->capacity()));
  s.set_inserts_total(inserts_total_);
  s.set_samples_total(samples_total_);
  const auto now = Clock::now();
  const double dt = std::chrono::duration<double>(now - last_stats_time_).count();
  if (dt > 0.0) {
    s.set_inserts_per_s(static_cast<double>(inserts_total_ - last_stats_inserts_) / dt);
    s.set_samples_per_s(static_cast<double>(samples_total_ - last_stats_samples_) / dt);
  }
  last_stats_time_ = now;
  last_stats_inserts_ = inserts_total_;
  last_stats_samples_ = samples_total_;
  s.set_rate_limiter_wait_s(wait_s_);
  for (const auto& [reason, count] : rejected_) (*s.mutable_rejected())[reason] = count;
  s.set_stale_priority_updates(stale_priority_updates_);
  s.set_batches_served(batches_served_);
  s.set_evicted_total(agent_->evicted() + evicted_before_restore_);
  s.set_chunk_sequence_gaps(sequence_gaps_);
  s.set_expert_inserts_runtime(expert_inserts_runtime_);
  return s;
}

}  // namespace col::replay
