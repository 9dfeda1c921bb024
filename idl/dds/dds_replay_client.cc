#include "idl/dds/dds_replay_client.h"

#include <spdlog/spdlog.h>

#include "idl/dds/topics.h"

namespace col::dds {

using Clock = std::chrono::steady_clock;

Result<std::unique_ptr<DdsReplayClient>> DdsReplayClient::Create(
    Participant& participant, const DdsReplayClientConfig& config) {
  if (config.max_in_flight < 1) return InvalidArgument("max_in_flight: must be >= 1");
  std::unique_ptr<DdsReplayClient> c(new DdsReplayClient(participant, config));
  if (config.insert) COL_RETURN_IF_ERROR(c->OpenInsertWriter());
  if (config.sample) {
    COL_ASSIGN_OR_RETURN(auto rq, Writer<SampleRequest>::Create(participant, kSampleRequests));
    c->requests_.emplace(std::move(rq));
    COL_ASSIGN_OR_RETURN(auto b, Reader<SampleBatch>::Create(participant, kSampleBatches));
    c->batches_.emplace(std::move(b));
    COL_ASSIGN_OR_RETURN(auto p, Writer<PriorityUpdate>::Create(participant, kPriorities));
    c->priorities_.emplace(std::move(p));
  }
  return c;
}

Status DdsReplayClient::OpenInsertWriter() {
  transitions_.reset();
  COL_ASSIGN_OR_RETURN(auto t, Writer<TransitionChunk>::Create(
                                   participant_, kTransitions,
                                   WriterOptions{.max_retry_time = config_.insert_retry_time}));
  transitions_.emplace(std::move(t));
  return Status::Ok();
}

Status DdsReplayClient::ReopenInsertWriter() {
  if (!transitions_) return FailedPrecondition("replay client opened without insert");
  return OpenInsertWriter();
}

int DdsReplayClient::insert_readers() const {
  return transitions_ ? transitions_->matched_readers() : 0;
}

Status DdsReplayClient::WaitForInsertReaders(std::chrono::milliseconds timeout) {
  if (!transitions_) return FailedPrecondition("replay client opened without insert");
  return transitions_->WaitForReaders(1, timeout);
}

Status DdsReplayClient::Insert(const TransitionChunk& chunk) {
  if (!transitions_) return FailedPrecondition("replay client opened without insert");
  return transitions_->Write(chunk);
}

Status DdsReplayClient::Request(const SampleSpec& spec) {
  SampleRequest r;
  r.set_learner_id(config_.learner_id);
  r.set_request_id(next_request_++);
  r.set_batch_size(static_cast<uint32_t>(spec.batch_size));
  r.set_expert_only(spec.expert_only);
  r.set_timeout_ms(static_cast<uint32_t>(config_.request_timeout_ms));
  in_flight_[r.request_id()] = Clock::now();
  return requests_->Write(r);
}

Result<bool> DdsReplayClient::Sample(const SampleSpec& spec, Batch* out) {
  if (!requests_) return FailedPrecondition("replay client opened without sample");
  if (expert_only_ != spec.expert_only) {
    // Late answers of the other kind are ignored by request id.
    in_flight_.clear();
    ready_.clear();
    expert_only_ = spec.expert_only;
  }
  if (ready_.empty()) {
    // Forget requests the replay never answered.
    const auto now = Clock::now();
    const auto expiry = std::chrono::milliseconds(3 * config_.request_timeout_ms + 1000);
    std::erase_if(in_flight_, [&](const auto& kv) { return now - kv.second > expiry; });
    while (static_cast<int>(in_flight_.size()) < config_.max_in_flight) {
      COL_RETURN_IF_ERROR(Request(spec));
    }
    COL_ASSIGN_OR_RETURN(auto batches, batches_->WaitTake(spec.timeout));
    for (const SampleBatch& sb : batches) {
      if (sb.learner_id() != config_.learner_id || in_flight_.erase(sb.request_id()) == 0) continue;
      inserts_total_ = std::max<uint64_t>(inserts_total_, sb.inserts_total());
      if (!sb.error().empty()) {
        ++batches_refused_;
        spdlog::debug("replay could not serve request {}: {}", sb.request_id(), sb.error());
        continue;
      }
      auto batch = BatchFromProto(sb);
      if (!batch.ok()) {
        ++batches_refused_;
        spdlog::warn("bad batch from replay: {}", batch.status().ToString());
        continue;
      }
      ready_.push_back(std::move(*batch));
    }
  }
  if (ready_.empty()) return false;
  *out = std::move(ready_.front());
  ready_.pop_front();
  ++batches_received_;
  return true;
}

Status DdsReplayClient::UpdatePriorities(std::span<const uint64_t> item_ids,
                                         std::span<const float> abs_td_errors) {
  if (!priorities_) return FailedPrecondition("replay client opened without sample");
  if (item_ids.size() != abs_td_errors.size()) {
    return InvalidArgument("priority update: " + std::to_string(item_ids.size()) + " ids but " +
                           std::to_string(abs_td_errors.size()) + " priorities");
  }
  PriorityUpdate pu;
  pu.set_learner_id(config_.learner_id);
  pu.mutable_item_id()->Add(item_ids.begin(), item_ids.end());
  pu.mutable_priority()->Add(abs_td_errors.begin(), abs_td_errors.end());
  return priorities_->Write(pu);
}

bool DdsReplayClient::connected() const {
  if (transitions_ && transitions_->matched_readers() == 0) return false;
  if (requests_ && (requests_->matched_readers() == 0 || batches_->matched_writers() == 0)) {
    return false;
  }
  return true;
}

Status DdsReplayClient::WaitForAcknowledgments(std::chrono::milliseconds timeout) {
  if (!transitions_) return Status::Ok();
  return transitions_->WaitForAcknowledgments(timeout);
}

}  // namespace col::dds
