// DdsVariableClient: the VariableClient of a distributed actor, the newest
// WeightSnapshot on col/weights (durable: a late-joining actor gets the current
// policy at once). Not thread-safe: one owner (the actor's stepping thread).
//
// Which snapshots it takes is WeightsGate's rule (below): only from the learner
// it matched, never a version far ahead of what it has seen, never one that
// locks out the newer ones. Refused snapshots are counted by reason and logged
// once a minute per reason.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idl/base/log.h"
#include "idl/core/variable_client.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"

namespace col::dds {

// The rule for which snapshot an actor takes; pure logic, no DDS, one owner
// (not thread-safe).
//   - The first snapshot taken binds the gate to its writer, the learner. While
//     that writer is matched and has published within kLearnerSilence,
//     snapshots from any other writer are refused (kNotMatchedLearner): a second
//     publisher on col/weights cannot take over. When it is gone, or silent that
//     long while another writer publishes (a killed learner's restarted
//     successor, seconds before the participant lease unmatches the dead one),
//     the next writer binds.
//   - A version more than kMaxVersionAhead above the newest version taken is
//     refused (kFarAhead) unless it comes from the bound learner (which may jump
//     after a long partition); a refused snapshot changes nothing, so it cannot
//     lock out the real ones that follow.
//   - Versions taken increase; an older or repeated one is skipped (kStale).
class WeightsGate {
 public:
  // Publications ahead of the newest version taken that are still believed
  // (col-learner counts its publications from 1: 10^4 of them are hours of training).
  static constexpr uint64_t kMaxVersionAhead = 10000;
  // How long the bound learner may publish nothing before another writer is
  // taken in its place. col-learner publishes every 50 updates (many times a
  // second here); the participant lease that unmatches a dead one is 10 s.
  // Fast DDS 2.9.1's writer liveliness would say it sooner but reports a lost
  // writer only at the participant lease (Fast DDS#4373; tried).
  static constexpr std::chrono::milliseconds kLearnerSilence{3000};

  enum class Verdict { kTake, kStale, kNotMatchedLearner, kFarAhead };
  static constexpr size_t kNumVerdicts = 4;
  static const char* VerdictName(Verdict v);

  // The verdict on `version` from `from`, given the writers matched now and the
  // time it arrived (`now`, non-decreasing); on kTake the gate records it (and
  // binds to `from` if unbound or if the bound learner fell silent).
  Verdict Judge(uint64_t version, const WriterId& from, const std::vector<WriterId>& matched,
                std::chrono::steady_clock::time_point now);

  const std::optional<WriterId>& learner() const { return learner_; }
  std::optional<uint64_t> newest_taken() const { return taken_; }

 private:
  std::optional<WriterId> learner_;
  std::optional<uint64_t> taken_;
  std::chrono::steady_clock::time_point learner_heard_{};  // its last snapshot, any verdict
};

class DdsVariableClient : public VariableClient {
 public:
  // `participant` outlives the client.
  static Result<std::unique_ptr<DdsVariableClient>> Create(Participant& participant);

  // The newest snapshot taken that WeightsGate lets through, if any.
  Result<std::optional<WeightSnapshot>> Poll() override;
  uint64_t newest_version() const override { return newest_version_; }
  // A learner publishes the snapshots (a writer is matched).
  bool connected() const { return weights_->matched_writers() > 0; }
  // Snapshots refused, by WeightsGate::Verdict (kTake's slot stays 0).
  uint64_t refused(WeightsGate::Verdict v) const { return refused_[static_cast<size_t>(v)]; }

 private:
  explicit DdsVariableClient(Reader<WeightSnapshot> reader) : weights_(std::move(reader)) {}
  std::optional<Reader<WeightSnapshot>> weights_;
  WeightsGate gate_;
  // Newest version of a snapshot the gate let through or skipped as stale
  // (refused ones do not count: a forged version must not fake "lag 0").
  uint64_t newest_version_ = 0;
  std::array<uint64_t, WeightsGate::kNumVerdicts> refused_{};
  EveryPeriod log_every_{std::chrono::minutes(1)};
};

}  // namespace col::dds
