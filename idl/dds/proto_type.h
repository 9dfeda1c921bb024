// ProtoType: the one Fast DDS TopicDataType that carries any protobuf message,
// in the layout of idl/dds/wire.h. An unbounded, unkeyed, non-plain type, so
// data sharing cannot be used and histories must allow payloads to grow
// (PREALLOCATED_WITH_REALLOC or DYNAMIC_*). Included only by idl/dds sources and
// tests; users go through Writer<T> and Reader<T>.
//
// Fast DDS calls serialize/deserialize from its own threads and the caller's;
// ProtoType holds only immutable state and is safe for that. A ProtoSample is
// owned by one thread at a time.
#pragma once

#include <cstdint>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <memory>
#include <string>

#include "idl/dds/wire.h"

namespace col::dds {

// The `void* data` Fast DDS passes to ProtoType. Write side: set `in` (or
// `raw_body` to forge a payload). Read side: set `out` and `decode`; after
// deserialize, `reject` says whether `out` holds a good message.
struct ProtoSample {
  // Write: the message to encode (not owned).
  const google::protobuf::Message* in = nullptr;
  // Write, tests and fault injection only: when set, these bytes are sent as the
  // body (instead of `in`) under a length field of raw_declared_length.
  const std::string* raw_body = nullptr;
  uint32_t raw_declared_length = 0;

  // Read: where deserialize parses the body (not owned unless `owned` holds it).
  google::protobuf::Message* out = nullptr;
  // Read: the size limit and unknown-field check applied before accepting.
  DecodeOptions decode;
  // Read result: kNone when *out is good.
  RejectReason reject = RejectReason::kNone;
  // Read result: payload length as received, header included.
  uint32_t payload_bytes = 0;

  // Set by ProtoType::createData, which gives the sample its own message.
  std::unique_ptr<google::protobuf::Message> owned;
};

class ProtoType : public eprosima::fastdds::dds::TopicDataType {
 public:
  // `prototype` fixes the message type (e.g. TransitionChunk::default_instance());
  // it must outlive the ProtoType (default instances live forever).
  // `initial_payload_bytes` is the size Fast DDS preallocates per history slot.
  ProtoType(const google::protobuf::Message& prototype, uint32_t initial_payload_bytes);

  // DDS type name for a protobuf type: "col.TransitionChunk" -> "col::TransitionChunk".
  static std::string DdsTypeName(const google::protobuf::Message& prototype);

  // Encodes ProtoSample::in (or raw_body). Returns false, writing nothing, when
  // the payload buffer is too small.
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  // Decodes into ProtoSample::out. Returns true whenever a verdict was reached:
  // a rejected payload is reported in ProtoSample::reject, so the reader can
  // count it and carry on.
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override;
  bool is_bounded() const override { return false; }
  bool is_plain() const override { return false; }

 private:
  const google::protobuf::Message& prototype_;
};

}  // namespace col::dds
