// `col-replay bench`: the replay's headline figures measured in-process on
// synthetic lander-shaped data (obs 8, action 2). Not thread-safe: one caller.
#pragma once

#include <cstdint>
#include <string>

#include "idl/base/status.h"

namespace col::replay {

struct BenchConfig {
  // Repetitions of each measurement; the median is reported.
  int runs = 5;
  // Transitions inserted per insert run, in chunks of chunk_steps, into a
  // fixed-ratio table whose ring (fixed_ratio_items) is already full.
  int64_t insert_transitions = 2000000;
  // Steps per TransitionChunk (actors send 64).
  uint32_t chunk_steps = 64;
  // Agent items in the fixed-ratio table (the paper's 5e5), plus 20 demo episodes.
  int64_t fixed_ratio_items = 500000;
  // Items in the prioritized table.
  int64_t per_items = 1000000;
  // Batch size sampled.
  int batch_size = 512;
  // Batches sampled (and priority updates made) per run.
  int iterations = 2000;
  // Seed of the data and the tables.
  uint64_t seed = 1;
  // Directory for the checkpoint measurement ("" skips it).
  std::string checkpoint_dir = "/tmp";
  // Report thread CPU time instead of wall time (on a shared machine CPU time
  // shows what the code costs; wall time also counts waiting for a core).
  bool cpu_time = false;
};

// Each figure uses the clock BenchConfig::cpu_time chose.
struct BenchResult {
  double insert_per_s = 0.0;       // transitions per second into a fixed-ratio table
  double sample512_us = 0.0;       // one fixed-ratio batch, microseconds
  double per_sample512_us = 0.0;   // one prioritized batch from per_items, microseconds
  double per_update512_us = 0.0;   // one priority update of batch_size ids, microseconds
  double to_checkpoint_s = 0.0;    // ToCheckpoint of the fixed-ratio table (lock held), seconds
  double save_checkpoint_s = 0.0;  // SaveCheckpoint of it to a temporary file, wall seconds
};

// Runs every measurement, logging each run at info level.
Result<BenchResult> RunBench(const BenchConfig& config);

}  // namespace col::replay
