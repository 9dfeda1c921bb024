#include "idl/dds/dds_variable_client.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "idl/dds/topics.h"

namespace col::dds {

const char* WeightsGate::VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kTake:
      return "take";
    case Verdict::kStale:
      return "stale";
    case Verdict::kNotMatchedLearner:
      return "not_matched_learner";
    case Verdict::kFarAhead:
      return "far_ahead";
  }
  return "unknown";
}

WeightsGate::Verdict WeightsGate::Judge(uint64_t version, const WriterId& from,
                                        const std::vector<WriterId>& matched,
                                        std::chrono::steady_clock::time_point now) {
  const bool from_learner = learner_ && *learner_ == from;
  if (from_learner) learner_heard_ = now;
  if (learner_ && !from_learner &&
      std::find(matched.begin(), matched.end(), *learner_) != matched.end() &&
      now - learner_heard_ < kLearnerSilence) {
    return Verdict::kNotMatchedLearner;
  }
  if (!from_learner && taken_ && version > *taken_ + kMaxVersionAhead) return Verdict::kFarAhead;
  if (from_learner && taken_ && version <= *taken_) return Verdict::kStale;
  learner_ = from;
  learner_heard_ = now;
  taken_ = version;
  return Verdict::kTake;
}

Result<std::unique_ptr<DdsVariableClient>> DdsVariableClient::Create(Participant& participant) {
  COL_ASSIGN_OR_RETURN(auto reader, Reader<WeightSnapshot>::Create(participant, kWeights));
  return std::unique_ptr<DdsVariableClient>(new DdsVariableClient(std::move(reader)));
}

Result<std::optional<WeightSnapshot>> DdsVariableClient::Poll() {
  COL_ASSIGN_OR_RETURN(auto snapshots, weights_->TakeReceived());
  if (snapshots.empty()) return std::optional<WeightSnapshot>();
  const std::vector<WriterId> matched = weights_->matched_writer_ids();
  const auto now = std::chrono::steady_clock::now();
  std::optional<WeightSnapshot> newest;
  for (auto& s : snapshots) {
    const uint64_t version = s.message.version();
    const std::optional<WriterId> before = gate_.learner();
    const WeightsGate::Verdict v = gate_.Judge(version, s.from, matched, now);
    if (v == WeightsGate::Verdict::kTake && before && !(*before == s.from)) {
      // Another learner (a restarted one, from its checkpoint): its versions count from
      // its own, which may be older.
      spdlog::info(
          "col/weights: a new col-learner (participant {}) publishes from version {}; "
          "the one before (participant {}) had reached {}",
          s.from.participant, version, before->participant, newest_version_);
      newest_version_ = version;
    }
    if (v == WeightsGate::Verdict::kTake || v == WeightsGate::Verdict::kStale) {
      newest_version_ = std::max(newest_version_, version);
      if (v == WeightsGate::Verdict::kTake) newest = std::move(s.message);
      continue;
    }
    ++refused_[static_cast<size_t>(v)];
    uint64_t suppressed = 0;
    if (log_every_.ShouldLog(WeightsGate::VerdictName(v), &suppressed)) {
      spdlog::warn(
          "col/weights: refused snapshot version {} from participant {} ({}; newest taken {} "
          "from {}); {} more since the last report",
          version, s.from.participant, WeightsGate::VerdictName(v),
          gate_.newest_taken().value_or(0),
          gate_.learner() ? gate_.learner()->participant : std::string("-"), suppressed);
    }
  }
  return newest;
}

}  // namespace col::dds
