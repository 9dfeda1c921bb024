#include "learner/train/progress.h"

#include <fmt/format.h>

#include <cstdio>
#include <utility>

#include "learner/algorithm.h"

namespace col::learner {
namespace {

std::string Duration(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  const int64_t t = static_cast<int64_t>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

}  // namespace

ProgressState MakeProgressState(std::string phase, uint64_t env_steps, uint64_t env_steps_total,
                                const Algorithm& learner, std::optional<double> last_eval) {
  ProgressState p;
  p.phase = std::move(phase);
  p.env_steps = env_steps;
  p.env_steps_total = env_steps_total;
  p.updates = learner.learner_step();
  p.pretrain_done = learner.pretrain_steps_done();
  p.pretrain_total = learner.pretrain_steps_total();
  p.last_eval = last_eval;
  return p;
}

ProgressLine::ProgressLine(double period_seconds, bool interactive, uint64_t env_steps,
                           uint64_t updates)
    : period_(period_seconds),
      interactive_(interactive),
      start_(std::chrono::steady_clock::now()),
      last_(start_),
      last_env_steps_(env_steps),
      last_updates_(updates) {}

std::string ProgressLine::Format(const ProgressState& s, double env_steps_per_s,
                                 double updates_per_s, double elapsed_s) {
  std::string eta = "?";
  if (s.phase == "pretrain" && s.pretrain_total > 0 && updates_per_s > 0) {
    eta = Duration(
        static_cast<double>(s.pretrain_total - std::min(s.pretrain_done, s.pretrain_total)) /
        updates_per_s);
  } else if (s.env_steps_total > 0 && env_steps_per_s > 0) {
    eta =
        Duration(static_cast<double>(s.env_steps_total - std::min(s.env_steps, s.env_steps_total)) /
                 env_steps_per_s);
  }
  std::string line = fmt::format("{:<8} | env {}", s.phase, s.env_steps);
  if (s.env_steps_total > 0) line += fmt::format("/{}", s.env_steps_total);
  line += fmt::format(" | upd {}", s.updates);
  if (s.phase == "pretrain" && s.pretrain_total > 0) {
    line += fmt::format(" (pre {}/{})", s.pretrain_done, s.pretrain_total);
  }
  line += s.last_eval ? fmt::format(" | eval {:.1f}", *s.last_eval) : " | eval -";
  line += fmt::format(" | {:.0f} st/s | {:.0f} upd/s", env_steps_per_s, updates_per_s);
  if (!s.extra.empty()) line += " | " + s.extra;
  line += fmt::format(" | {} | ETA {}", Duration(elapsed_s), eta);
  return line;
}

void ProgressLine::Update(const ProgressState& s, bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double dt = std::chrono::duration<double>(now - last_).count();
  if (!force && (period_ <= 0 || dt < period_)) return;  // period 0: the forced (last) line only
  // A counter that went back (a replay restored from an older checkpoint, a
  // second replay's stats) is a rate of 0, never an unsigned wrap to 1e19.
  const auto rate = [dt](uint64_t now_count, uint64_t then_count) {
    return dt > 0 && now_count >= then_count ? static_cast<double>(now_count - then_count) / dt
                                             : 0.0;
  };
  const double steps_rate = rate(s.env_steps, last_env_steps_);
  const double upd_rate = rate(s.updates, last_updates_);
  const std::string line =
      Format(s, steps_rate, upd_rate, std::chrono::duration<double>(now - start_).count());
  if (interactive_) {
    std::fprintf(stderr, "\r\033[K%s", line.c_str());
    drawn_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
  last_ = now;
  last_env_steps_ = s.env_steps;
  last_updates_ = s.updates;
}

void ProgressLine::Finish() {
  if (interactive_ && drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace col::learner
