#include "idl/dds/proto_type.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include "idl/base/status.h"

namespace col::dds {

ProtoType::ProtoType(const google::protobuf::Message& prototype, uint32_t initial_payload_bytes)
    : prototype_(prototype) {
  setName(DdsTypeName(prototype).c_str());
  m_typeSize = std::max(initial_payload_bytes, kWireHeaderBytes);
  m_isGetKeyDefined = false;
  // No XTypes type object: the payload is opaque octets to DDS.
  auto_fill_type_object(false);
  auto_fill_type_information(false);
}

std::string ProtoType::DdsTypeName(const google::protobuf::Message& prototype) {
  std::string name = prototype.GetDescriptor()->full_name();
  std::string out;
  out.reserve(name.size() + 4);
  for (char c : name) {
    if (c == '.') {
      out += "::";
    } else {
      out += c;
    }
  }
  return out;
}

bool ProtoType::serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  const auto* sample = static_cast<const ProtoSample*>(data);
  uint32_t written = 0;
  if (sample->raw_body != nullptr) {
    written = EncodeRawPayload(*sample->raw_body, sample->raw_declared_length, payload->data,
                               payload->max_size);
  } else {
    COL_CHECK(sample->in != nullptr);
    written = EncodePayload(*sample->in, payload->data, payload->max_size);
  }
  if (written == 0) return false;
  payload->length = written;
  payload->encapsulation = CDR_LE;
  return true;
}

bool ProtoType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  auto* sample = static_cast<ProtoSample*>(data);
  COL_CHECK(sample->out != nullptr);
  sample->payload_bytes = payload->length;
  sample->reject = DecodePayload(payload->data, payload->length, sample->decode, sample->out);
  return true;
}

std::function<uint32_t()> ProtoType::getSerializedSizeProvider(void* data) {
  const auto* sample = static_cast<const ProtoSample*>(data);
  return [sample]() -> uint32_t {
    const size_t n = sample->raw_body != nullptr ? kWireHeaderBytes + sample->raw_body->size()
                                                 : EncodedSize(*sample->in);
    // Larger than uint32 cannot be sent; serialize then fails on the short buffer.
    return n > UINT32_MAX ? UINT32_MAX : static_cast<uint32_t>(n);
  };
}

void* ProtoType::createData() {
  auto* sample = new ProtoSample;
  sample->owned.reset(prototype_.New());
  sample->out = sample->owned.get();
  return sample;
}

void ProtoType::deleteData(void* data) { delete static_cast<ProtoSample*>(data); }

bool ProtoType::getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) {
  return false;  // unkeyed: every topic is one instance
}

}  // namespace col::dds
