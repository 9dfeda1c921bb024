// DdsReplayClient: the ReplayClient of a distributed run, col-replay over DDS.
// Inserts go out on col/transitions; Sample keeps up to max_in_flight requests
// outstanding on col/sample_requests and takes the answers addressed to this
// learner from col/sample_batches; priorities go out on col/priorities. It opens
// only the endpoints its role needs (an actor inserts, a learner samples). Not
// thread-safe: one owner thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>

#include "idl/core/replay_client.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/writer.h"
#include "idl/proto/replay.pb.h"

namespace col::dds {

struct DdsReplayClientConfig {
  bool insert = false;  // open col/transitions (actors)
  bool sample = false;  // open col/sample_requests, col/sample_batches, col/priorities (learners)
  // Held-back chunks return DeadlineExceeded after this long (the actor retries,
  // polling weights and control in between).
  std::chrono::milliseconds insert_retry_time{500};
  uint32_t learner_id = 0;        // tags requests; replies for other learners are ignored
  int max_in_flight = 2;          // sample requests outstanding (keeps the learner busy)
  int request_timeout_ms = 1000;  // longest the replay may hold a request (rate limiter)
};

class DdsReplayClient : public ReplayClient {
 public:
  // `participant` outlives the client.
  static Result<std::unique_ptr<DdsReplayClient>> Create(Participant& participant,
                                                         const DdsReplayClientConfig& config);

  Status Insert(const TransitionChunk& chunk) override;
  // Waits at most spec.timeout for an answer. A change of spec.expert_only
  // forgets the requests (and answers) of the other kind, so the first batch of
  // the RL phase is never an expert-only one.
  Result<bool> Sample(const SampleSpec& spec, Batch* out) override;
  Status UpdatePriorities(std::span<const uint64_t> item_ids,
                          std::span<const float> abs_td_errors) override;
  uint64_t inserts_total() const override { return inserts_total_; }

  // The replay's endpoints for this client's role are matched.
  bool connected() const;
  // Replaces the col/transitions writer with a new one (another GUID, so the
  // replay matches it afresh). For a way to the replay that lost chunks sent
  // again to it; whatever the old writer had not delivered is dropped with it
  // (the actor keeps and sends again what the replay lacks).
  Status ReopenInsertWriter();
  // Readers matched by the col/transitions writer (0 without insert).
  int insert_readers() const;
  // Waits until the col/transitions writer matched a reader; DeadlineExceeded otherwise.
  Status WaitForInsertReaders(std::chrono::milliseconds timeout);
  // Waits until the replay acknowledged every chunk written (shutdown).
  Status WaitForAcknowledgments(std::chrono::milliseconds timeout);
  // Batches taken and trained on so far, and those the replay answered with an error
  // or that failed conversion (counted, logged at debug/warn level).
  uint64_t batches_received() const { return batches_received_; }
  uint64_t batches_refused() const { return batches_refused_; }
  int requests_in_flight() const { return static_cast<int>(in_flight_.size()); }

 private:
  DdsReplayClient(Participant& participant, const DdsReplayClientConfig& config)
      : participant_(participant), config_(config) {}
  Status Request(const SampleSpec& spec);
  Status OpenInsertWriter();

  Participant& participant_;
  const DdsReplayClientConfig config_;
  std::optional<Writer<TransitionChunk>> transitions_;
  std::optional<Writer<SampleRequest>> requests_;
  std::optional<Reader<SampleBatch>> batches_;
  std::optional<Writer<PriorityUpdate>> priorities_;
  std::map<uint64_t, std::chrono::steady_clock::time_point> in_flight_;  // request id -> sent
  std::deque<Batch> ready_;          // answers taken but not yet returned
  std::optional<bool> expert_only_;  // kind of the requests in flight
  uint64_t next_request_ = 1;
  uint64_t inserts_total_ = 0;
  uint64_t batches_received_ = 0;
  uint64_t batches_refused_ = 0;
};

}  // namespace col::dds
