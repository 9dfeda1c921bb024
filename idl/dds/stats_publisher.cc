#include "idl/dds/stats_publisher.h"

#include <utility>

#include "idl/base/clock.h"
#include "idl/dds/topics.h"

namespace col::dds {

StatsPeriod::StatsPeriod(double period_s, Clock::time_point start)
    : period_s_(period_s), last_(start) {
  COL_CHECK_MSG(period_s > 0, "StatsPeriod: period_s must be positive");
}

std::optional<double> StatsPeriod::Due(Clock::time_point now) {
  const double dt = ToSeconds(now - last_);
  if (dt < period_s_) return std::nullopt;
  last_ = now;
  return dt;
}

double StatsPeriod::Restart(Clock::time_point now) {
  const double dt = ToSeconds(now - last_);
  last_ = now;
  return dt;
}

Result<StatsPublisher> StatsPublisher::Create(Participant& participant, std::string source,
                                              double period_s) {
  if (!(period_s > 0)) {
    return InvalidArgument("stats period " + std::to_string(period_s) + " s: must be positive");
  }
  COL_ASSIGN_OR_RETURN(auto writer, Writer<Stats>::Create(participant, kStats));
  return StatsPublisher(std::move(writer), std::move(source), period_s);
}

StatsPublisher::StatsPublisher(Writer<Stats> writer, std::string source, double period_s)
    : writer_(std::move(writer)), source_(std::move(source)), period_(period_s) {}

Status StatsPublisher::MaybePublish(const Fill& fill, Clock::time_point now) {
  const std::optional<double> dt = period_.Due(now);
  if (!dt) return Status::Ok();
  return Write(fill, *dt);
}

Status StatsPublisher::Publish(const Fill& fill, Clock::time_point now) {
  return Write(fill, period_.Restart(now));
}

Status StatsPublisher::Write(const Fill& fill, double interval_s) {
  Stats s;
  s.set_source(source_);
  s.set_wall_time(UnixSeconds());
  fill(s, interval_s);
  return writer_.Write(s);
}

}  // namespace col::dds
