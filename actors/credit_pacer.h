// CreditPacer: a distributed actor's pacing by col-replay's insert credit
// (docs/architecture.md, "Pacing by insert credit"): the col/insert_credit reader
// and a CreditGate, the wait for the first credit after discovery, the pause
// bookkeeping (pauses, seconds paused) and the log lines when the pacing mode
// changes. Between steps the actor asks MayStep; on a refusal the pacer has
// called `on_pause` (flush open chunks, publish stats) and waited at most 1 ms
// for credit, and the actor polls weights and control and asks again.
// Not thread-safe: one owner (the actor's stepping thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <utility>

#include "actors/credit_gate.h"
#include "idl/base/status.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/proto/credit.pb.h"

namespace col::actors {

class CreditPacer {
 public:
  using Clock = std::chrono::steady_clock;

  // Opens col/insert_credit on `participant` (which outlives the pacer).
  // `incarnation`: the actor process's nonce (CreditGate).
  static Result<std::unique_ptr<CreditPacer>> Create(dds::Participant& participant,
                                                     uint32_t actor_id, CreditGateConfig config,
                                                     uint64_t incarnation = 0);

  // True when the actor, which has added `added` transitions and sent `sent` of
  // them, may step its `num_envs` environments now. Otherwise: on the first
  // refusal of a pause `on_pause` ran (granted steps waiting in open chunks go out
  // now); every refusal waited at most 1 ms for new credit; `between` (stats) ran.
  Result<bool> MayStep(uint64_t added, uint64_t sent, int num_envs,
                       const std::function<Status()>& on_pause,
                       const std::function<Status()>& between);

  // The newest credit and this actor's grant in it.
  const CreditGate& gate() const { return gate_; }
  // Credit messages taken so far (a change means a new one arrived).
  uint64_t credits_taken() const { return credits_taken_; }
  // Stepping (re)starts now: the grace before "no credit" is logged, and the
  // wait for a first credit, count from here.
  void Restart() { pacing_since_ = Clock::now(); }

  Pacing pacing(Clock::time_point now) const { return gate_.pacing(now); }
  uint64_t pauses() const { return pauses_; }
  // Seconds paused so far, the running pause included.
  double wait_s(Clock::time_point now) const {
    return wait_s_ +
           (paused_since_ ? std::chrono::duration<double>(now - *paused_since_).count() : 0.0);
  }

 private:
  CreditPacer(dds::Reader<InsertCredit> reader, uint32_t actor_id, CreditGateConfig config,
              uint64_t incarnation)
      : credit_(std::move(reader)), gate_(actor_id, config, incarnation), config_(config) {}
  void Take(const InsertCredit& credit, Clock::time_point now);
  void LogPacing(Pacing p);

  std::optional<dds::Reader<InsertCredit>> credit_;
  CreditGate gate_;
  const CreditGateConfig config_;
  std::optional<Pacing> logged_pacing_;
  Clock::time_point logged_at_{};                  // when logged_pacing_ was logged
  Clock::time_point pacing_since_ = Clock::now();  // grace before "no credit" is logged
  std::optional<Clock::time_point> paused_since_;
  std::optional<std::pair<Clock::time_point, uint64_t>> last_credit_;  // receipt time, sequence
  uint64_t pauses_ = 0;
  uint64_t credits_taken_ = 0;
  double wait_s_ = 0;
};

}  // namespace col::actors
