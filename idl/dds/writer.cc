#include "idl/dds/writer.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <fastdds/dds/common/InstanceHandle.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <thread>

#include "idl/base/mutex.h"
#include "idl/dds/dds_status.h"
#include "idl/dds/endpoint_qos.h"
#include "idl/dds/participant_impl.h"
#include "idl/dds/proto_type.h"

namespace col::dds {

namespace fdds = eprosima::fastdds::dds;
using RC = eprosima::fastrtps::types::ReturnCode_t;

// The listener only records the matched count and wakes waiters: no work on
// Fast DDS's threads.
struct WriterCore::Impl : public fdds::DataWriterListener {
  Impl(ParticipantImpl* p, const TopicSpec& s, const WriterOptions& o)
      : participant(p), spec(s), options(o) {
    participant->endpoints.fetch_add(1);
  }

  // Reverse of creation: DataWriter, Publisher, Topic reference.
  ~Impl() override {
    if (writer != nullptr) {
      auto rc = publisher->delete_datawriter(writer);
      if (rc != RC::RETCODE_OK)
        spdlog::warn("{}", FromReturnCode(rc, Name("deleting writer")).ToString());
    }
    if (publisher != nullptr) participant->native()->delete_publisher(publisher);
    if (topic != nullptr) participant->ReleaseTopic(topic);
    participant->endpoints.fetch_sub(1);
  }

  void on_publication_matched(fdds::DataWriter*,
                              const fdds::PublicationMatchedStatus& status) override {
    {
      MutexLock lock(&mu);
      matched = status.current_count;
    }
    cv.notify_all();
  }

  std::string Name(const std::string& what) const { return what + " on " + std::string(spec.name); }

  Status WriteSample(ProtoSample* sample) {
    const auto deadline = std::chrono::steady_clock::now() + options.max_retry_time;
    auto backoff = options.initial_backoff;
    uint64_t attempts = 0;
    for (;;) {
      ++attempts;
      RC rc = writer->write(sample, fdds::HANDLE_NIL);
      if (rc == RC::RETCODE_OK) {
        written.fetch_add(1, std::memory_order_relaxed);
        return Status::Ok();
      }
      if (rc != RC::RETCODE_TIMEOUT) return FromReturnCode(rc, Name("write"));
      // Fast DDS 2.9.1 returns a spurious TIMEOUT from a full KEEP_ALL history
      // long before max_blocking_time; the sample was not written, so retry.
      timeout_retries.fetch_add(1, std::memory_order_relaxed);
      if (std::chrono::steady_clock::now() >= deadline) {
        return DeadlineExceeded(Name("write") + ": DDS timed out " + std::to_string(attempts) +
                                " times over " + std::to_string(options.max_retry_time.count()) +
                                " ms (history full: is a reader not taking samples?)");
      }
      std::this_thread::sleep_for(backoff);
      backoff = std::min(backoff * 2, options.max_backoff);
    }
  }

  ParticipantImpl* const participant;
  const TopicSpec spec;
  const WriterOptions options;
  fdds::Topic* topic = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::DataWriter* writer = nullptr;
  std::atomic<uint64_t> written{0};
  std::atomic<uint64_t> timeout_retries{0};
  Mutex mu;
  std::condition_variable cv;
  int matched COL_GUARDED_BY(mu) = 0;
};

Result<std::unique_ptr<WriterCore>> WriterCore::Create(Participant& participant,
                                                       const TopicSpec& spec,
                                                       const google::protobuf::Message& prototype,
                                                       const WriterOptions& options) {
  COL_CHECK_MSG(prototype.GetDescriptor()->full_name() == spec.message_type,
                "Writer message type differs from the topic's message_type");
  ParticipantImpl& p = participant.impl();
  auto impl = std::make_unique<Impl>(&p, spec, options);
  COL_ASSIGN_OR_RETURN(impl->topic, p.AcquireTopic(spec, prototype));
  impl->publisher = p.native()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (impl->publisher == nullptr) return Internal(impl->Name("could not create DDS publisher"));
  fdds::DataWriterQos qos;
  if (impl->publisher->get_datawriter_qos_from_profile(p.config.writer_profile, qos) !=
      RC::RETCODE_OK) {
    return NotFound("DDS data_writer profile '" + p.config.writer_profile + "' is not in " +
                    p.profile_file);
  }
  ApplyTopicQos(spec.qos, &qos);
  impl->writer = impl->publisher->create_datawriter(impl->topic, qos, impl.get(),
                                                    fdds::StatusMask::publication_matched());
  if (impl->writer == nullptr) {
    return Internal(impl->Name("could not create DDS data writer") +
                    " (inconsistent QoS? see Fast DDS log above)");
  }
  return std::unique_ptr<WriterCore>(new WriterCore(std::move(impl)));
}

WriterCore::WriterCore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WriterCore::~WriterCore() = default;

Status WriterCore::Write(const google::protobuf::Message& message) {
  const size_t body = message.ByteSizeLong();
  if (body > impl_->spec.qos.max_payload_bytes) {
    return InvalidArgument(impl_->Name("write") + ": " + message.GetDescriptor()->name() + " of " +
                           std::to_string(body) + " bytes exceeds the topic's limit of " +
                           std::to_string(impl_->spec.qos.max_payload_bytes));
  }
  ProtoSample sample;
  sample.in = &message;
  return impl_->WriteSample(&sample);
}

Status WriterCore::WriteRaw(const std::string& body, uint32_t declared_length) {
  ProtoSample sample;
  sample.raw_body = &body;
  sample.raw_declared_length = declared_length;
  return impl_->WriteSample(&sample);
}

int WriterCore::matched_readers() const {
  MutexLock lock(&impl_->mu);
  return impl_->matched;
}

Status WriterCore::WaitForReaders(int n, std::chrono::milliseconds timeout) {
  MutexLock lock(&impl_->mu);
  if (!lock.WaitFor(impl_->cv, timeout,
                    [&]() COL_REQUIRES(impl_->mu) { return impl_->matched >= n; })) {
    return DeadlineExceeded(impl_->Name("waiting for readers") + ": " +
                            std::to_string(impl_->matched) + " of " + std::to_string(n) +
                            " matched after " + std::to_string(timeout.count()) + " ms");
  }
  return Status::Ok();
}

Status WriterCore::WaitForAcknowledgments(std::chrono::milliseconds timeout) {
  const auto ms = timeout.count();
  eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ms / 1000),
                                   static_cast<uint32_t>((ms % 1000) * 1000000));
  return FromReturnCode(impl_->writer->wait_for_acknowledgments(d),
                        impl_->Name("waiting for acknowledgments"));
}

uint64_t WriterCore::written() const { return impl_->written.load(std::memory_order_relaxed); }
uint64_t WriterCore::timeout_retries() const {
  return impl_->timeout_retries.load(std::memory_order_relaxed);
}
const TopicSpec& WriterCore::spec() const { return impl_->spec; }

}  // namespace col::dds
