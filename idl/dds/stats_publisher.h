// Periodic col/stats reports. StatsPeriod is the timing alone (no DDS, unit-tested
// on its own): a report is due once `period_s` has passed since the previous one,
// and the report learns the seconds since the previous one, for its rates.
// StatsPublisher owns the process's col/stats writer and a StatsPeriod: each
// report gets the process's source name and the wall time, the caller's fill
// callback adds its role's counters, and it is written.
//
//   COL_ASSIGN_OR_RETURN(auto stats, dds::StatsPublisher::Create(*participant_, "col-learner",
//                                                               c_.stats_seconds));
//   stats_.emplace(std::move(stats));
//   ...  // in the loop:
//   COL_RETURN_IF_ERROR(stats_->MaybePublish([&](Stats& s, double interval_s) {
//     s.mutable_learner()->set_updates_per_s((step - step0) / interval_s);
//     step0 = step;  // the fill runs only when a report goes out
//   }));
//   ...  // at shutdown, a last report whatever the period:
//   COL_RETURN_IF_ERROR(stats_->Publish(fill));
//
// Not thread-safe: one owner thread calls MaybePublish and Publish (the writer
// itself could be shared, the period state cannot).
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include "idl/base/status.h"
#include "idl/dds/participant.h"
#include "idl/dds/writer.h"
#include "idl/proto/stats.pb.h"

namespace col::dds {

class StatsPeriod {
 public:
  using Clock = std::chrono::steady_clock;

  // The first report is due `period_s` after `start`. REQUIRES: period_s > 0.
  explicit StatsPeriod(double period_s, Clock::time_point start = Clock::now());

  // When at least period_s passed since the previous report (or the start): the
  // seconds since then, and the next interval starts at `now`. Otherwise nullopt.
  std::optional<double> Due(Clock::time_point now);

  // For a report sent regardless of the period: the seconds since the previous
  // report; the next interval starts at `now`.
  double Restart(Clock::time_point now);

  double period_s() const { return period_s_; }

 private:
  double period_s_;
  Clock::time_point last_;
};

class StatsPublisher {
 public:
  using Clock = StatsPeriod::Clock;
  // Adds the role's counters to `message` (source and wall_time are set);
  // `interval_s` is the time since the previous report.
  using Fill = std::function<void(Stats& message, double interval_s)>;

  // Opens the col/stats writer. `source` is the process's address ("col-replay",
  // "col-actor/3"). InvalidArgument when period_s is not positive.
  static Result<StatsPublisher> Create(Participant& participant, std::string source,
                                       double period_s);

  // Fills and writes a report when one is due; Ok without writing otherwise.
  Status MaybePublish(const Fill& fill, Clock::time_point now = Clock::now());
  // Fills and writes a report now (the final one at shutdown).
  Status Publish(const Fill& fill, Clock::time_point now = Clock::now());

  const std::string& source() const { return source_; }

 private:
  StatsPublisher(Writer<Stats> writer, std::string source, double period_s);
  Status Write(const Fill& fill, double interval_s);

  Writer<Stats> writer_;
  std::string source_;
  StatsPeriod period_;
};

}  // namespace col::dds
