// The col-replay process body: a ReplayTable served over DDS. It takes
// col/transitions and col/demonstrations into the buffers, answers each
// col/sample_requests message with one col/sample_batches message (request id
// echoed), applies col/priorities, publishes col/stats periodically, and
// checkpoints on a period and at shutdown (SIGINT/SIGTERM or CONTROL_SHUTDOWN).
// With a blocking rate limiter it publishes the insert credit on
// col/insert_credit (CreditLedger), so actors pace instead of blocking.
//
// RunReplayService has one owner thread; inside, an ingest thread, a serving
// thread and a credit thread (all joined before it returns) share the
// thread-safe table. `stop` may be set from a signal handler.
#pragma once

#include <atomic>
#include <string>

#include "idl/base/status.h"
#include "idl/dds/participant.h"
#include "replay/insert_credit.h"
#include "replay/table.h"

namespace col::replay {

struct ReplayServiceConfig {
  // Environment registry name; its spec is what every chunk is checked against.
  std::string env = "lunar-lander-continuous";
  // Demonstration file loaded into the expert buffer at start ("" = none). Not
  // loaded again when a checkpoint was restored (the checkpoint holds it).
  std::string demos;
  // Buffers, selector, rate limiter, limits and seed.
  ReplayTableConfig table;
  // Checkpoint file ("" = never checkpoint).
  std::string checkpoint_path;
  // Seconds between periodic checkpoints (0 = only at shutdown).
  double checkpoint_seconds = 600.0;
  // Restore from checkpoint_path at start when the file exists.
  bool restore = false;
  // Seconds between ReplayStats messages on col/stats.
  double stats_seconds = 2.0;
  // Period at which the insert credit is recomputed and, when it changed,
  // published on col/insert_credit (ms; 0 = never publish: actors fall back to
  // back-pressure). It is republished unchanged every 250 ms.
  uint32_t credit_period_ms = 5;
  // Who shares the credit.
  CreditLedgerConfig credit;
  // Longest a sample request may wait for the rate limiter, whatever it asks (ms).
  uint32_t max_request_timeout_ms = 60000;
  // Seconds to look, at start, for another col-replay on the domain (a writer of
  // col/sample_batches from another participant): found, this one refuses to
  // run. 0 = do not look.
  double exclusive_check_seconds = 2.0;
  // DDS profile and domain.
  dds::ParticipantConfig dds;
};

// Runs until `stop` is set or a CONTROL_SHUTDOWN for "col-replay" (or everyone)
// arrives; then closes the table, joins its threads and writes a final
// checkpoint. Errors: a bad config, env, demo file or checkpoint, or DDS setup.
Status RunReplayService(const ReplayServiceConfig& config, const std::atomic<bool>& stop);

}  // namespace col::replay
