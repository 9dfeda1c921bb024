// The Fast DDS side of a Participant, shared by Writer and Reader: the native
// participant and its topics, which DDS allows only once per name and
// participant, so they are reference-counted here. Internal to idl/dds.
// A ParticipantImpl is safe for concurrent use: AcquireTopic/ReleaseTopic take
// its mutex, `endpoints` is atomic and the rest is immutable; the Participant
// that owns it creates and destroys it.
#pragma once

#include <atomic>
#include <cstddef>
#include <map>
#include <string>

#include "idl/base/mutex.h"
#include "idl/base/status.h"
#include "idl/dds/participant.h"
#include "idl/dds/topics.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace google::protobuf {
class Message;
}  // namespace google::protobuf

namespace col::dds {

// `n` bytes as dotted lower-case hex ("01.0f.2a"), as Fast DDS prints GUIDs.
std::string GuidPrefixString(const unsigned char* bytes, size_t n);

class ParticipantImpl {
 public:
  ParticipantImpl(ParticipantConfig config, std::string profile_file, int domain_id,
                  eprosima::fastdds::dds::DomainParticipant* participant);
  ~ParticipantImpl();

  // The topic for `spec`, registering its ProtoType on first use. Each
  // successful call must be paired with ReleaseTopic.
  Result<eprosima::fastdds::dds::Topic*> AcquireTopic(const TopicSpec& spec,
                                                      const google::protobuf::Message& prototype);
  void ReleaseTopic(eprosima::fastdds::dds::Topic* topic);

  eprosima::fastdds::dds::DomainParticipant* native() const { return participant_; }

  const ParticipantConfig config;
  const std::string profile_file;
  const int domain_id;
  // Writers and Readers alive on this participant.
  std::atomic<int> endpoints{0};

 private:
  struct TopicEntry {
    eprosima::fastdds::dds::Topic* topic = nullptr;
    int refs = 0;
  };
  eprosima::fastdds::dds::DomainParticipant* const participant_;
  Mutex mu_;
  std::map<std::string, TopicEntry> topics_ COL_GUARDED_BY(mu_);  // by topic name
};

}  // namespace col::dds
