#include "replay/rate_limiter.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace col::replay {

RateLimiterConfig RateLimiterConfig::MinSize(int64_t min_size) {
  RateLimiterConfig c;
  c.min_size_to_sample = min_size;
  c.samples_per_insert = 1.0;
  c.min_diff = -std::numeric_limits<double>::infinity();
  c.max_diff = std::numeric_limits<double>::infinity();
  return c;
}

RateLimiterConfig RateLimiterConfig::SampleToInsertRatio(double samples_per_insert,
                                                         int64_t min_size, double error_buffer,
                                                         bool block_inserts) {
  RateLimiterConfig c;
  c.min_size_to_sample = min_size;
  c.samples_per_insert = samples_per_insert;
  const double offset = samples_per_insert * static_cast<double>(min_size);
  c.min_diff = offset - error_buffer;
  c.max_diff = block_inserts ? offset + error_buffer : std::numeric_limits<double>::infinity();
  return c;
}

Status ValidateRateLimiterConfig(const RateLimiterConfig& c) {
  if (c.min_size_to_sample < 0) {
    return InvalidArgument("rate limiter: min_size_to_sample " +
                           std::to_string(c.min_size_to_sample) + " is negative");
  }
  if (!std::isfinite(c.samples_per_insert) || c.samples_per_insert <= 0.0) {
    return InvalidArgument("rate limiter: samples_per_insert must be positive and finite");
  }
  if (std::isnan(c.min_diff) || std::isnan(c.max_diff) || c.min_diff > c.max_diff) {
    return InvalidArgument("rate limiter: min_diff " + std::to_string(c.min_diff) +
                           " must not exceed max_diff " + std::to_string(c.max_diff));
  }
  // Reverb's rule: the band must let one insert through, or a blocked pair of
  // insert and sample could wait on each other forever.
  if (std::isfinite(c.max_diff) && c.max_diff - c.min_diff < c.samples_per_insert) {
    return InvalidArgument("rate limiter: max_diff - min_diff must be at least samples_per_insert");
  }
  return Status::Ok();
}

RateLimiter::RateLimiter(const RateLimiterConfig& config)
    : config_(config), max_diff_finite_(std::isfinite(config.max_diff)) {
  COL_CHECK(ValidateRateLimiterConfig(config).ok());
}

double RateLimiter::Diff() const {
  return static_cast<double>(inserts_) * config_.samples_per_insert - static_cast<double>(samples_);
}

Status RateLimiter::CheckSample(int64_t n) const {
  if (static_cast<int64_t>(inserts_) < config_.min_size_to_sample) {
    return FailedPrecondition("rate limiter: " + std::to_string(inserts_) +
                              " agent transitions inserted, sampling needs " +
                              std::to_string(config_.min_size_to_sample));
  }
  const double diff = Diff();
  if (diff - static_cast<double>(n) < config_.min_diff) {
    const double needed =
        std::ceil((config_.min_diff + static_cast<double>(n) - diff) / config_.samples_per_insert);
    return FailedPrecondition("rate limiter: learner is ahead of samples_per_insert " +
                              std::to_string(config_.samples_per_insert) + ", needs " +
                              std::to_string(static_cast<int64_t>(needed)) + " more inserts");
  }
  return Status::Ok();
}

Status RateLimiter::CheckInsert(int64_t n) const {
  if (!max_diff_finite_) return Status::Ok();
  // As in Reverb, inserts below the min size are never held: sampling cannot
  // start before them.
  if (static_cast<int64_t>(inserts_) + n <= config_.min_size_to_sample) return Status::Ok();
  // A chunk is admitted as a unit when its first transition fits, so a chunk
  // larger than the band cannot deadlock against a waiting sampler.
  const double diff = Diff();
  if (diff + config_.samples_per_insert > config_.max_diff) {
    const double behind = diff + config_.samples_per_insert - config_.max_diff;
    return FailedPrecondition(
        "rate limiter: actors are ahead of samples_per_insert " +
        std::to_string(config_.samples_per_insert) + ", waiting for the learner to sample " +
        std::to_string(static_cast<int64_t>(std::ceil(behind))) + " more transitions");
  }
  return Status::Ok();
}

std::optional<int64_t> RateLimiter::InsertCredit() const {
  if (!max_diff_finite_) return std::nullopt;
  // Below the min size inserts are never held; beyond it each insert needs
  // diff + samples_per_insert <= max_diff, and diff grows by samples_per_insert each.
  const int64_t below_min =
      std::max<int64_t>(0, config_.min_size_to_sample - static_cast<int64_t>(inserts_));
  const double room = (config_.max_diff - Diff()) / config_.samples_per_insert;
  const int64_t by_ratio = room >= 1.0 ? static_cast<int64_t>(std::floor(room)) : 0;
  return std::max(below_min, by_ratio);
}

std::optional<int64_t> RateLimiter::CreditCapacity() const {
  if (!max_diff_finite_) return std::nullopt;
  return static_cast<int64_t>(
      std::floor((config_.max_diff - config_.min_diff) / config_.samples_per_insert));
}

Status RateLimiter::CheckBatchFits(int64_t n) const {
  if (max_diff_finite_ &&
      config_.max_diff - config_.min_diff < config_.samples_per_insert + static_cast<double>(n)) {
    return InvalidArgument("rate limiter: a batch of " + std::to_string(n) +
                           " can never be served: max_diff - min_diff (" +
                           std::to_string(config_.max_diff - config_.min_diff) +
                           ") must be at least samples_per_insert + batch size");
  }
  return Status::Ok();
}

}  // namespace col::replay
