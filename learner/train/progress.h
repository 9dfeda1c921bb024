// ProgressLine: the one live status line of a long run (col-train, col-launch):
// phase, env steps, updates, latest evaluation, rates and ETA. On a terminal it
// redraws in place; otherwise it prints a line every period. Not thread-safe:
// one owner.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace col::learner {

class Algorithm;

struct ProgressState {
  std::string phase;  // "pretrain" or "train"
  uint64_t env_steps = 0;
  uint64_t env_steps_total = 0;  // 0 = unknown
  uint64_t updates = 0;
  uint64_t pretrain_done = 0;
  uint64_t pretrain_total = 0;
  std::optional<double> last_eval;
  std::string extra;  // appended as is (e.g. "lag 2" for distributed runs)
};

// The state of a run of `learner`: its update counts and its config's pre-training
// budget, with the caller's phase, env steps (of `env_steps_total`) and last evaluation.
ProgressState MakeProgressState(std::string phase, uint64_t env_steps, uint64_t env_steps_total,
                                const Algorithm& learner, std::optional<double> last_eval);

class ProgressLine {
 public:
  // `env_steps` and `updates` are the counts the process starts from (a resumed
  // run's): the first line's rates count only this process's work.
  ProgressLine(double period_seconds, bool interactive, uint64_t env_steps = 0,
               uint64_t updates = 0);
  // Prints when the period has passed since the last line, or with `force`
  // (the run's last line); a period <= 0 prints the forced lines only.
  void Update(const ProgressState& state, bool force = false);
  // Ends an in-place line with a newline.
  void Finish();

  // The text of a line, for tests: rates from the last two updates.
  static std::string Format(const ProgressState& s, double env_steps_per_s, double updates_per_s,
                            double elapsed_s);

 private:
  const double period_;
  const bool interactive_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  uint64_t last_env_steps_ = 0, last_updates_ = 0;
};

}  // namespace col::learner
