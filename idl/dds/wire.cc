#include "idl/dds/wire.h"

#include <google/protobuf/message.h>
#include <google/protobuf/unknown_field_set.h>

#include <cstring>
#include <limits>

namespace col::dds {
namespace {

constexpr uint8_t kCdrBigEndian = 0x00;
constexpr uint8_t kCdrLittleEndian = 0x01;

void WriteHeader(uint32_t body_length, uint8_t* buf) {
  buf[0] = 0x00;
  buf[1] = kCdrLittleEndian;
  buf[2] = 0x00;
  buf[3] = 0x00;
  buf[4] = static_cast<uint8_t>(body_length);
  buf[5] = static_cast<uint8_t>(body_length >> 8);
  buf[6] = static_cast<uint8_t>(body_length >> 16);
  buf[7] = static_cast<uint8_t>(body_length >> 24);
}

}  // namespace

const char* RejectReasonName(RejectReason reason) {
  switch (reason) {
    case RejectReason::kNone:
      return "none";
    case RejectReason::kMalformed:
      return "malformed";
    case RejectReason::kTruncated:
      return "truncated";
    case RejectReason::kOversized:
      return "oversized";
    case RejectReason::kWrongType:
      return "wrong_type";
  }
  return "unknown";
}

uint64_t RejectCounts::total() const {
  uint64_t sum = 0;
  for (uint64_t n : by_reason) sum += n;
  return sum;
}

std::map<std::string, uint64_t> RejectCounts::ToMap() const {
  std::map<std::string, uint64_t> out;
  for (size_t i = 1; i < kNumRejectReasons; ++i) {
    if (by_reason[i] != 0) out[RejectReasonName(static_cast<RejectReason>(i))] = by_reason[i];
  }
  return out;
}

size_t EncodedSize(const google::protobuf::Message& message) {
  return kWireHeaderBytes + message.ByteSizeLong();
}

uint32_t EncodePayload(const google::protobuf::Message& message, uint8_t* buf, size_t capacity) {
  const size_t body = message.ByteSizeLong();
  if (body > std::numeric_limits<uint32_t>::max() - kWireHeaderBytes) return 0;
  if (capacity < kWireHeaderBytes + body) return 0;
  WriteHeader(static_cast<uint32_t>(body), buf);
  // ByteSizeLong above refreshed the cached sizes this call relies on.
  message.SerializeWithCachedSizesToArray(buf + kWireHeaderBytes);
  return static_cast<uint32_t>(kWireHeaderBytes + body);
}

uint32_t EncodeRawPayload(const std::string& body, uint32_t declared_length, uint8_t* buf,
                          size_t capacity) {
  if (body.size() > std::numeric_limits<uint32_t>::max() - kWireHeaderBytes) return 0;
  if (capacity < kWireHeaderBytes + body.size()) return 0;
  WriteHeader(declared_length, buf);
  std::memcpy(buf + kWireHeaderBytes, body.data(), body.size());
  return static_cast<uint32_t>(kWireHeaderBytes + body.size());
}

RejectReason DecodePayload(const uint8_t* data, size_t length, const DecodeOptions& options,
                           google::protobuf::Message* out) {
  if (data == nullptr || length < kWireHeaderBytes) return RejectReason::kMalformed;
  if (data[0] != 0x00 || (data[1] != kCdrLittleEndian && data[1] != kCdrBigEndian)) {
    return RejectReason::kMalformed;
  }
  const uint8_t* p = data + 4;
  const uint32_t body_length =
      data[1] == kCdrLittleEndian
          ? (uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24)
          : (uint32_t{p[3]} | uint32_t{p[2]} << 8 | uint32_t{p[1]} << 16 | uint32_t{p[0]} << 24);
  if (body_length > options.max_body_bytes) return RejectReason::kOversized;
  if (body_length > length - kWireHeaderBytes) return RejectReason::kTruncated;
  if (body_length > static_cast<uint32_t>(std::numeric_limits<int>::max())) {
    return RejectReason::kOversized;
  }
  if (!out->ParseFromArray(data + kWireHeaderBytes, static_cast<int>(body_length))) {
    return RejectReason::kMalformed;
  }
  if (options.reject_unknown_fields && !out->GetReflection()->GetUnknownFields(*out).empty()) {
    return RejectReason::kWrongType;
  }
  return RejectReason::kNone;
}

}  // namespace col::dds
