// Writer<T>: publishes protobuf messages of type T on one col topic. It owns its
// DDS Publisher and DataWriter (the Topic is shared through the Participant),
// created in that order and deleted in reverse. Write is safe for concurrent use
// from several threads (do not write one message object from two threads at once);
// creation and destruction have one owner. Destroy before the Participant.
//
//   COL_ASSIGN_OR_RETURN(auto writer, dds::Writer<TransitionChunk>::Create(*participant,
//                                                                         dds::kTransitions));
//   COL_RETURN_IF_ERROR(writer.Write(chunk));
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "idl/base/status.h"
#include "idl/dds/participant.h"
#include "idl/dds/topics.h"

namespace google::protobuf {
class Message;
}  // namespace google::protobuf

namespace col::dds {

struct WriterOptions {
  // How long one Write keeps retrying while DDS reports RETCODE_TIMEOUT: a full
  // reliable history whose readers do not acknowledge, or Fast DDS 2.9.1's
  // spurious KEEP_ALL timeout (which a retry clears). Then DeadlineExceeded.
  std::chrono::milliseconds max_retry_time{10000};
  // First back-off between retries; doubles up to max_backoff.
  std::chrono::microseconds initial_backoff{50};
  std::chrono::microseconds max_backoff{5000};
};

// The untyped writer behind Writer<T>. Also used directly by tests and tools that
// forge payloads (WriteRaw).
class WriterCore {
 public:
  // `prototype` must be of the topic's message type (checked).
  static Result<std::unique_ptr<WriterCore>> Create(Participant& participant, const TopicSpec& spec,
                                                    const google::protobuf::Message& prototype,
                                                    const WriterOptions& options);
  ~WriterCore();
  WriterCore(const WriterCore&) = delete;
  WriterCore& operator=(const WriterCore&) = delete;

  // Publishes `message`. InvalidArgument when its body exceeds the topic's
  // max_payload_bytes; DeadlineExceeded when DDS kept timing out for
  // max_retry_time; other DDS failures as their Status.
  Status Write(const google::protobuf::Message& message);

  // Publishes a payload with body `body` under a length field of
  // `declared_length` (forging truncated, foreign or oversized payloads). No size check.
  Status WriteRaw(const std::string& body, uint32_t declared_length);

  // Readers currently matched (discovered, QoS-compatible).
  int matched_readers() const;
  // Waits until at least `n` readers are matched; DeadlineExceeded otherwise.
  Status WaitForReaders(int n, std::chrono::milliseconds timeout);
  // Waits until every matched reliable reader acknowledged every sample written.
  Status WaitForAcknowledgments(std::chrono::milliseconds timeout);

  // Samples written, and RETCODE_TIMEOUTs retried, since creation.
  uint64_t written() const;
  uint64_t timeout_retries() const;
  const TopicSpec& spec() const;

 private:
  struct Impl;
  explicit WriterCore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

template <typename T>
class Writer {
 public:
  static Result<Writer> Create(Participant& participant, const Topic<T>& topic,
                               const WriterOptions& options = {}) {
    COL_ASSIGN_OR_RETURN(
        auto core, WriterCore::Create(participant, topic.spec, T::default_instance(), options));
    return Writer(std::move(core));
  }

  // See WriterCore::Write.
  Status Write(const T& message) { return core_->Write(message); }

  int matched_readers() const { return core_->matched_readers(); }
  Status WaitForReaders(int n, std::chrono::milliseconds timeout) {
    return core_->WaitForReaders(n, timeout);
  }
  Status WaitForAcknowledgments(std::chrono::milliseconds timeout) {
    return core_->WaitForAcknowledgments(timeout);
  }
  uint64_t written() const { return core_->written(); }
  uint64_t timeout_retries() const { return core_->timeout_retries(); }
  const TopicSpec& spec() const { return core_->spec(); }

 private:
  explicit Writer(std::unique_ptr<WriterCore> core) : core_(std::move(core)) {}
  std::unique_ptr<WriterCore> core_;
};

}  // namespace col::dds
