// The col-learner process body: the same learner::Learner col-train runs,
// composed with a DdsReplayClient (batches from col-replay with a bounded number
// of requests in flight, PER priorities back) and col/weights (a snapshot every
// publish_every updates). Pre-training, then RL until the replay has taken
// env_steps agent transitions; metrics.csv / episodes.csv from the actors'
// episode summaries; learner checkpoints on a period, on shutdown and at the end.
// The TrainConfig is col-train's, so a config file means the same in both.
// RunLearner has one owner thread; `stop` may be set from a signal handler.
#pragma once

#include <atomic>
#include <cstdint>

#include "idl/base/status.h"
#include "idl/dds/participant.h"
#include "learner/train/train_config.h"

namespace col::learner {

struct LearnerServiceConfig {
  TrainConfig train;        // algorithm, schedule, run folder (same keys as col-train)
  uint32_t learner_id = 0;  // tags requests; replies for other learners are ignored
  int max_in_flight = 2;    // sample requests outstanding (keeps the learner busy)
  int publish_every = 50;   // updates between weight snapshots
  // Longest a due snapshot waits for every weights reader to acknowledge the
  // previous one (WeightsHold; 0 = never wait).
  int weights_hold_ms = 1000;
  int request_timeout_ms = 1000;  // longest the replay may hold a request (rate limiter)
  double stats_seconds = 2.0;     // period of LearnerStats on col/stats
  bool shutdown_at_end = true;  // send CONTROL_SHUTDOWN to every process when env_steps is reached
  // Seconds to look, at start, for another learner on the domain (a writer of
  // col/weights from another participant): found, this one refuses. 0 = do not look.
  double exclusive_check_seconds = 2.0;
  // Seconds between checkpoints in the RL phase, besides train.checkpoint_every's
  // env steps (0 = by env steps only), so a killed learner loses little.
  double checkpoint_seconds = 60.0;
  dds::ParticipantConfig dds;  // profile, domain
};

Status RunLearner(const LearnerServiceConfig& config, const std::string& resolved_config_text,
                  const std::atomic<bool>& stop);

}  // namespace col::learner
