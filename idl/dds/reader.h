// Reader<T>: receives protobuf messages of type T from one col topic. It owns its
// DDS Subscriber and DataReader (the Topic is shared through the Participant),
// created in that order and deleted in reverse. Samples are taken and parsed on
// the owner's thread (Take / WaitTake); the DDS listener only wakes that thread.
// Payloads that are malformed, truncated, oversized or of another message type
// are rejected, counted by reason, logged once per reason per minute, and
// skipped; good samples after them keep flowing.
//
// Not thread-safe: one owner calls Take/WaitTake. The counters (rejected(),
// taken(), matched_writers()) may be read from any thread. Destroy before the
// Participant.
//
//   COL_ASSIGN_OR_RETURN(auto reader, dds::Reader<TransitionChunk>::Create(*participant,
//                                                                         dds::kTransitions));
//   COL_ASSIGN_OR_RETURN(auto chunks, reader.WaitTake(std::chrono::milliseconds(100)));
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "idl/base/status.h"
#include "idl/dds/participant.h"
#include "idl/dds/topics.h"
#include "idl/dds/wire.h"

namespace google::protobuf {
class Message;
}  // namespace google::protobuf

namespace col::dds {

// Who wrote a sample: its writer's GUID, split as DDS tools print it. The
// participant part is the GUID prefix Participant::guid_prefix() reports (with
// DDS Security, derived from the writer's authenticated certificate).
struct WriterId {
  std::string participant;  // GUID prefix, 12 bytes: "01.0f.2a.b3.…"
  std::string entity;       // entity id within that participant, 4 bytes: "00.00.01.03"
  bool operator==(const WriterId&) const = default;
};

// A taken sample and who wrote it.
template <typename T>
struct Received {
  T message;
  WriterId from;
};

struct ReaderOptions {
  // Bodies larger than this are rejected as "oversized"; 0 = the topic's max_payload_bytes.
  uint32_t max_payload_bytes = 0;
  // Reject bodies that leave unknown fields after parsing ("wrong_type"). See DecodeOptions.
  bool reject_unknown_fields = true;
};

// The untyped reader behind Reader<T>.
class ReaderCore {
 public:
  // `prototype` must be of the topic's message type (checked).
  static Result<std::unique_ptr<ReaderCore>> Create(Participant& participant, const TopicSpec& spec,
                                                    const google::protobuf::Message& prototype,
                                                    const ReaderOptions& options);
  ~ReaderCore();
  ReaderCore(const ReaderCore&) = delete;
  ReaderCore& operator=(const ReaderCore&) = delete;

  // Takes the next good sample into *out (same type as the prototype): true when
  // one was taken, false when none is waiting. Rejected payloads on the way are
  // counted and dropped.
  // `from` (optional) receives the sample's writer.
  Result<bool> TakeNext(google::protobuf::Message* out, WriterId* from = nullptr);
  // Blocks until the listener signals new data or `deadline` passes; true when signalled.
  bool WaitForData(std::chrono::steady_clock::time_point deadline);

  int matched_writers() const;
  // The writers matched now (as the listener saw them match and unmatch).
  std::vector<WriterId> matched_writer_ids() const;
  // Waits until at least `n` writers are matched; DeadlineExceeded otherwise.
  Status WaitForWriters(int n, std::chrono::milliseconds timeout);

  RejectCounts rejected() const;
  // Good samples delivered since creation.
  uint64_t taken() const;
  const TopicSpec& spec() const;

 private:
  struct Impl;
  explicit ReaderCore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

template <typename T>
class Reader {
 public:
  // How many samples Take and WaitTake return at most by default.
  static constexpr size_t kDefaultMaxTake = 256;

  static Result<Reader> Create(Participant& participant, const Topic<T>& topic,
                               const ReaderOptions& options = {}) {
    COL_ASSIGN_OR_RETURN(
        auto core, ReaderCore::Create(participant, topic.spec, T::default_instance(), options));
    return Reader(std::move(core));
  }

  // Up to `max` good samples waiting now, oldest first; empty when none. Never blocks.
  Result<std::vector<T>> Take(size_t max = kDefaultMaxTake) {
    std::vector<T> out;
    while (out.size() < max) {
      T message;
      COL_ASSIGN_OR_RETURN(bool got, core_->TakeNext(&message));
      if (!got) break;
      out.push_back(std::move(message));
    }
    return out;
  }

  // Like Take, with each sample's writer.
  Result<std::vector<Received<T>>> TakeReceived(size_t max = kDefaultMaxTake) {
    std::vector<Received<T>> out;
    while (out.size() < max) {
      Received<T> r;
      COL_ASSIGN_OR_RETURN(bool got, core_->TakeNext(&r.message, &r.from));
      if (!got) break;
      out.push_back(std::move(r));
    }
    return out;
  }

  // Like Take, but waits up to `timeout` for the first sample; empty on timeout.
  Result<std::vector<T>> WaitTake(std::chrono::milliseconds timeout, size_t max = kDefaultMaxTake) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      COL_ASSIGN_OR_RETURN(std::vector<T> out, Take(max));
      if (!out.empty() || !core_->WaitForData(deadline)) return out;
    }
  }

  // Like WaitTake, with each sample's writer.
  Result<std::vector<Received<T>>> WaitTakeReceived(std::chrono::milliseconds timeout,
                                                    size_t max = kDefaultMaxTake) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      COL_ASSIGN_OR_RETURN(std::vector<Received<T>> out, TakeReceived(max));
      if (!out.empty() || !core_->WaitForData(deadline)) return out;
    }
  }

  int matched_writers() const { return core_->matched_writers(); }
  std::vector<WriterId> matched_writer_ids() const { return core_->matched_writer_ids(); }
  Status WaitForWriters(int n, std::chrono::milliseconds timeout) {
    return core_->WaitForWriters(n, timeout);
  }
  // Rejected payloads by reason since creation.
  RejectCounts rejected() const { return core_->rejected(); }
  uint64_t taken() const { return core_->taken(); }
  const TopicSpec& spec() const { return core_->spec(); }

 private:
  explicit Reader(std::unique_ptr<ReaderCore> core) : core_(std::move(core)) {}
  std::unique_ptr<ReaderCore> core_;
};

}  // namespace col::dds
