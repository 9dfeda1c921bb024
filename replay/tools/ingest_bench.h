// `col-replay bench-ingest`: the replay's ingest rate over DDS, between real
// processes. The driver (this process) starts a real `col-replay serve`, then N
// publisher processes streaming valid lander-shaped TransitionChunks on
// col/transitions as fast as reliable KEEP_ALL allows, and one sampler process
// asking for batches on col/sample_requests meanwhile; it measures from the
// replay's own col/stats counters (inserts_total, batches_served). The children
// are this binary in a hidden role; all are ended by their pids. Not a test:
// nothing is asserted, but a run fails when transitions were lost or rejected.
// Not thread-safe: one caller.
#pragma once

#include <cstdint>
#include <string>

#include "idl/base/status.h"
#include "idl/dds/participant.h"

namespace col::replay {

struct IngestBenchConfig {
  // Publisher processes (actors).
  int publishers = 4;
  // Steps per TransitionChunk (col-actor sends 64).
  uint32_t chunk_steps = 64;
  // Measured window, seconds, after `warmup_seconds` of ingest.
  double seconds = 10.0;
  double warmup_seconds = 2.0;
  // Repetitions; the median is reported.
  int runs = 3;
  // Batch size of the sampler's requests.
  int batch_size = 512;
  // Sampler's request rate (a learner's pace; 0 = as fast as the replay answers,
  // one request in flight).
  double batches_per_s = 300.0;
  // Agent FIFO capacity of the served replay (the paper's 5e5; it fills in the warmup).
  int64_t agent_capacity = 500000;
  // Profile and domain of every process (use a private domain: the bench floods it).
  dds::ParticipantConfig dds;

  // Internal: "publisher" or "sampler" runs this process as that child.
  std::string role;
  // Internal: the publisher's actor id.
  uint32_t actor_id = 0;
};

struct IngestBenchResult {
  double ingest_per_s = 0.0;   // transitions accepted by the replay per second (median)
  double batches_per_s = 0.0;  // batches the replay served per second (median)
  double chunks_per_s = 0.0;   // ingest_per_s / chunk_steps
  // CPU (user + system, all threads, from /proc) per accepted chunk in the window
  // (medians): what the rate costs, less sensitive to a busy machine than the rate.
  double replay_cpu_us_per_chunk = 0.0;
  double publisher_cpu_us_per_chunk = 0.0;  // all publishers together
};

// Runs the driver. Each run is logged at info level; a run whose replay did not
// account for every published transition (stored + rejected) is an error.
Result<IngestBenchResult> RunIngestBench(const IngestBenchConfig& config);

// The child roles (config.role set). Run until SIGTERM / SIGINT, then print one
// "key=value" line on stdout (publisher: published_chunks=N, sampler:
// batches_received=N errors=M). Errors: DDS setup, no col-replay matched, a
// failed write or take (col-replay's main turns them into exit code 1).
Status RunIngestPublisher(const IngestBenchConfig& config);
Status RunIngestSampler(const IngestBenchConfig& config);

}  // namespace col::replay
