// RateLimiter: Reverb's rate limiter, deciding whether a training batch may be
// sampled or a chunk inserted now, from the agent inserts and training samples
// it has seen. diff = inserts x samples_per_insert - samples must stay within
// [min_diff, max_diff]: a sample of n needs diff - n >= min_diff (the learner
// waits for the actors), an insert needs diff + samples_per_insert <= max_diff
// (the actors wait for the learner). Sampling also needs
// min_size_to_sample agent inserts. Expert-only (pre-training) batches and
// demonstration inserts are not limited.
//
// Not thread-safe: the ReplayTable calls it under its lock and does the waiting
// (condition variables with a deadline) itself.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>

#include "idl/base/status.h"

namespace col::replay {

struct RateLimiterConfig {
  // Agent transitions that must have been inserted before a training batch is served.
  int64_t min_size_to_sample = 1000;
  // Target transitions sampled per agent transition inserted. CoL: 0.5 updates
  // per env step at batch 512 = 256.
  double samples_per_insert = 256.0;
  // Lower bound of diff. CoL's default is Reverb's SampleToInsertRatio(256, 1000,
  // error_buffer = 25,600): the learner may run 50 batches (one code cycle of
  // 100 env steps / 50 updates) ahead of the ratio before it waits.
  double min_diff = 256.0 * 1000 - 25600.0;
  // Upper bound of diff. Infinite by default: actors are never blocked, a slow
  // learner just falls behind the ratio.
  double max_diff = std::numeric_limits<double>::infinity();

  // Reverb's MinSize: no ratio, sampling waits only for min_size inserts.
  static RateLimiterConfig MinSize(int64_t min_size);
  // Reverb's SampleToInsertRatio: diff kept within spi x min_size +- error_buffer.
  // block_inserts = false leaves max_diff infinite (CoL's choice).
  static RateLimiterConfig SampleToInsertRatio(double samples_per_insert, int64_t min_size,
                                               double error_buffer, bool block_inserts);
};

// Checks the config; InvalidArgument names the bad field.
Status ValidateRateLimiterConfig(const RateLimiterConfig& config);

class RateLimiter {
 public:
  explicit RateLimiter(const RateLimiterConfig& config);

  // Ok when a training batch of n may be sampled now, else FailedPrecondition
  // with the reason ("agent buffer has 300 inserts, needs 1000").
  Status CheckSample(int64_t n) const;
  // Ok when n agent transitions may be inserted now, else FailedPrecondition.
  // A chunk goes in as a unit when its first transition fits the band.
  Status CheckInsert(int64_t n) const;
  // InvalidArgument when a batch of n could never be served while inserts are
  // held (a finite band narrower than samples_per_insert + n would deadlock).
  Status CheckBatchFits(int64_t n) const;

  // Agent transitions that may be inserted now, one after another, without any
  // of them waiting (what actors are granted when they pace by credit); nullopt
  // when inserts never block. Sampling raises it, inserting lowers it.
  std::optional<int64_t> InsertCredit() const;
  // The band max_diff - min_diff in transitions: the most credit there is once
  // sampling has started (before, the inserts missing to min_size_to_sample can
  // be more). nullopt when inserts never block.
  std::optional<int64_t> CreditCapacity() const;

  void Sampled(int64_t n) { samples_ += static_cast<uint64_t>(n); }
  void Inserted(int64_t n) { inserts_ += static_cast<uint64_t>(n); }

  uint64_t inserts() const { return inserts_; }
  uint64_t samples() const { return samples_; }
  // Sets the counters (checkpoint restore).
  void Restore(uint64_t inserts, uint64_t samples) { inserts_ = inserts, samples_ = samples; }

  const RateLimiterConfig& config() const { return config_; }
  // True when an insert can ever block (finite max_diff).
  bool CanBlockInserts() const { return max_diff_finite_; }

 private:
  double Diff() const;

  const RateLimiterConfig config_;
  const bool max_diff_finite_;
  uint64_t inserts_ = 0;
  uint64_t samples_ = 0;
};

}  // namespace col::replay
