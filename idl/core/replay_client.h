// ReplayClient (Reverb's and Acme's name): what the learner and the actors see of
// the replay, whether it is a ReplayTable in the same process
// (replay/client/local_replay_client.h) or col-replay over DDS
// (replay/client/dds_replay_client.h). Implementations are not thread-safe: one
// owner thread each (an actor's stepping thread, the learner's training thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <span>

#include "idl/base/status.h"
#include "idl/core/batch.h"
#include "idl/proto/transitions.pb.h"

namespace col {

// What one Sample asks for.
struct SampleSpec {
  int batch_size = 512;      // rows of the batch
  bool expert_only = false;  // pre-training: every row from the expert buffer
  // Longest the call waits for a batch (the replay's rate limiter may hold it back).
  std::chrono::milliseconds timeout{0};
};

class ReplayClient {
 public:
  virtual ~ReplayClient() = default;

  // Inserts one chunk of agent transitions. DeadlineExceeded: the replay held it
  // back (rate limiter); the caller may retry the same chunk.
  virtual Status Insert(const TransitionChunk& chunk) = 0;

  // Draws one batch into `out`. Ok(true): `out` holds it. Ok(false): none was
  // ready within spec.timeout (not an error; ask again). An error is a failure
  // of the transport or of the replay itself.
  virtual Result<bool> Sample(const SampleSpec& spec, Batch* out) = 0;

  // New priorities for items of earlier batches (prioritized replay), the
  // learner's |TD error| per item: the replay's selector adds its epsilon and
  // applies its exponent, once.
  virtual Status UpdatePriorities(std::span<const uint64_t> item_ids,
                                  std::span<const float> abs_td_errors) = 0;

  // Agent transitions the replay has accepted in all (the run's env steps as the
  // replay sees them; over DDS, as of the newest batch).
  virtual uint64_t inserts_total() const = 0;
};

}  // namespace col
