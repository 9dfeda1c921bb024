#include "idl/dds/reader.h"

#include <fastdds/rtps/common/InstanceHandle.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <condition_variable>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "idl/base/log.h"
#include "idl/base/mutex.h"
#include "idl/dds/dds_status.h"
#include "idl/dds/endpoint_qos.h"
#include "idl/dds/participant_impl.h"
#include "idl/dds/proto_type.h"

namespace col::dds {

namespace fdds = eprosima::fastdds::dds;
using RC = eprosima::fastrtps::types::ReturnCode_t;

namespace {
WriterId ToWriterId(const eprosima::fastrtps::rtps::GUID_t& guid) {
  return WriterId{GuidPrefixString(guid.guidPrefix.value, sizeof(guid.guidPrefix.value)),
                  GuidPrefixString(guid.entityId.value, sizeof(guid.entityId.value))};
}
}  // namespace

// The listener only flags new data / records the matched count and wakes the
// owner: parsing happens in TakeNext on the owner's thread.
struct ReaderCore::Impl : public fdds::DataReaderListener {
  Impl(ParticipantImpl* p, const TopicSpec& s, const ReaderOptions& o) : participant(p), spec(s) {
    decode.max_body_bytes =
        o.max_payload_bytes != 0 ? o.max_payload_bytes : s.qos.max_payload_bytes;
    decode.reject_unknown_fields = o.reject_unknown_fields;
    participant->endpoints.fetch_add(1);
  }

  // Reverse of creation: DataReader, Subscriber, Topic reference.
  ~Impl() override {
    if (reader != nullptr) {
      auto rc = subscriber->delete_datareader(reader);
      if (rc != RC::RETCODE_OK)
        spdlog::warn("{}", FromReturnCode(rc, Name("deleting reader")).ToString());
    }
    if (subscriber != nullptr) participant->native()->delete_subscriber(subscriber);
    if (topic != nullptr) participant->ReleaseTopic(topic);
    participant->endpoints.fetch_sub(1);
  }

  void on_data_available(fdds::DataReader*) override {
    {
      MutexLock lock(&mu);
      data_signalled = true;
    }
    cv.notify_all();
  }

  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& status) override {
    {
      MutexLock lock(&mu);
      matched = status.current_count;
      const WriterId id =
          ToWriterId(eprosima::fastrtps::rtps::iHandle2GUID(status.last_publication_handle));
      if (status.current_count_change > 0) {
        matched_ids.push_back(id);
      } else if (status.current_count_change < 0) {
        matched_ids.erase(std::remove(matched_ids.begin(), matched_ids.end(), id),
                          matched_ids.end());
      }
    }
    cv.notify_all();
  }

  std::string Name(const std::string& what) const { return what + " on " + std::string(spec.name); }

  void CountReject(RejectReason reason, uint32_t payload_bytes) {
    rejected[static_cast<size_t>(reason)].fetch_add(1, std::memory_order_relaxed);
    uint64_t suppressed = 0;
    if (log_every.ShouldLog(RejectReasonName(reason), &suppressed)) {
      spdlog::warn(
          "{}: rejected payload ({}) of {} bytes (expected {}, body limit {}); {} more "
          "since the last report; still delivering good samples",
          spec.name, RejectReasonName(reason), payload_bytes, spec.message_type,
          decode.max_body_bytes, suppressed);
    }
  }

  ParticipantImpl* const participant;
  const TopicSpec spec;
  DecodeOptions decode;
  fdds::Topic* topic = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  fdds::DataReader* reader = nullptr;
  std::array<std::atomic<uint64_t>, kNumRejectReasons> rejected{};
  std::atomic<uint64_t> taken{0};
  EveryPeriod log_every{std::chrono::minutes(1)};
  mutable Mutex mu;
  std::condition_variable cv;
  bool data_signalled COL_GUARDED_BY(mu) = false;
  int matched COL_GUARDED_BY(mu) = 0;
  std::vector<WriterId> matched_ids COL_GUARDED_BY(mu);  // the writers matched now
};

Result<std::unique_ptr<ReaderCore>> ReaderCore::Create(Participant& participant,
                                                       const TopicSpec& spec,
                                                       const google::protobuf::Message& prototype,
                                                       const ReaderOptions& options) {
  COL_CHECK_MSG(prototype.GetDescriptor()->full_name() == spec.message_type,
                "Reader message type differs from the topic's message_type");
  ParticipantImpl& p = participant.impl();
  auto impl = std::make_unique<Impl>(&p, spec, options);
  COL_ASSIGN_OR_RETURN(impl->topic, p.AcquireTopic(spec, prototype));
  impl->subscriber = p.native()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (impl->subscriber == nullptr) return Internal(impl->Name("could not create DDS subscriber"));
  fdds::DataReaderQos qos;
  if (impl->subscriber->get_datareader_qos_from_profile(p.config.reader_profile, qos) !=
      RC::RETCODE_OK) {
    return NotFound("DDS data_reader profile '" + p.config.reader_profile + "' is not in " +
                    p.profile_file);
  }
  ApplyTopicQos(spec.qos, &qos);
  impl->reader = impl->subscriber->create_datareader(
      impl->topic, qos, impl.get(),
      fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
  if (impl->reader == nullptr) {
    return Internal(impl->Name("could not create DDS data reader") +
                    " (inconsistent QoS? see Fast DDS log above)");
  }
  return std::unique_ptr<ReaderCore>(new ReaderCore(std::move(impl)));
}

ReaderCore::ReaderCore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ReaderCore::~ReaderCore() = default;

Result<bool> ReaderCore::TakeNext(google::protobuf::Message* out, WriterId* from) {
  ProtoSample sample;
  sample.out = out;
  sample.decode = impl_->decode;
  fdds::SampleInfo info;
  for (;;) {
    RC rc = impl_->reader->take_next_sample(&sample, &info);
    if (rc == RC::RETCODE_NO_DATA) return false;
    COL_RETURN_IF_ERROR(FromReturnCode(rc, impl_->Name("take")));
    if (!info.valid_data) continue;  // a writer went away: no payload
    if (sample.reject == RejectReason::kNone) {
      impl_->taken.fetch_add(1, std::memory_order_relaxed);
      if (from != nullptr) *from = ToWriterId(info.sample_identity.writer_guid());
      return true;
    }
    impl_->CountReject(sample.reject, sample.payload_bytes);
  }
}

bool ReaderCore::WaitForData(std::chrono::steady_clock::time_point deadline) {
  MutexLock lock(&impl_->mu);
  const bool signalled = lock.WaitUntil(
      impl_->cv, deadline, [&]() COL_REQUIRES(impl_->mu) { return impl_->data_signalled; });
  impl_->data_signalled = false;
  return signalled;
}

std::vector<WriterId> ReaderCore::matched_writer_ids() const {
  MutexLock lock(&impl_->mu);
  return impl_->matched_ids;
}

int ReaderCore::matched_writers() const {
  MutexLock lock(&impl_->mu);
  return impl_->matched;
}

Status ReaderCore::WaitForWriters(int n, std::chrono::milliseconds timeout) {
  MutexLock lock(&impl_->mu);
  if (!lock.WaitFor(impl_->cv, timeout,
                    [&]() COL_REQUIRES(impl_->mu) { return impl_->matched >= n; })) {
    return DeadlineExceeded(impl_->Name("waiting for writers") + ": " +
                            std::to_string(impl_->matched) + " of " + std::to_string(n) +
                            " matched after " + std::to_string(timeout.count()) + " ms");
  }
  return Status::Ok();
}

RejectCounts ReaderCore::rejected() const {
  RejectCounts counts;
  for (size_t i = 0; i < kNumRejectReasons; ++i) {
    counts.by_reason[i] = impl_->rejected[i].load(std::memory_order_relaxed);
  }
  return counts;
}

uint64_t ReaderCore::taken() const { return impl_->taken.load(std::memory_order_relaxed); }
const TopicSpec& ReaderCore::spec() const { return impl_->spec; }

}  // namespace col::dds
