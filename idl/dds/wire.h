// The byte layout of a protobuf message on a col DDS topic, and the checks a
// reader applies before it trusts a payload. No Fast DDS types here, so the
// encoding can be tested and reused without a participant.
//
// Layout (wire-compatible with an IDL struct holding one sequence<octet>):
//   bytes 0-1  CDR encapsulation id, 0x0001 (CDR little endian) or 0x0000 (big endian)
//   bytes 2-3  encapsulation options, 0
//   bytes 4-7  uint32 body length, in the encapsulation's byte order
//   bytes 8-   the protobuf serialization of the message (body length bytes)
//
// The functions are pure and safe to call from any thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

namespace google::protobuf {
class Message;
}  // namespace google::protobuf

namespace col::dds {

// Bytes before the protobuf body: encapsulation header and length.
inline constexpr uint32_t kWireHeaderBytes = 8;

// Why a received payload was not delivered.
enum class RejectReason : uint8_t {
  kNone = 0,   // delivered
  kMalformed,  // bad encapsulation header, or the body is not valid protobuf
  kTruncated,  // fewer body bytes than the length field announces
  kOversized,  // body longer than the reader's size limit (not parsed)
  kWrongType,  // parsed, but fields the expected message does not have were left over
};
inline constexpr size_t kNumRejectReasons = 5;

// "malformed", "truncated", "oversized", "wrong_type" ("none" for kNone).
const char* RejectReasonName(RejectReason reason);

// Rejected payloads of one reader, by reason. A plain value.
struct RejectCounts {
  std::array<uint64_t, kNumRejectReasons> by_reason{};  // indexed by RejectReason

  uint64_t operator[](RejectReason r) const { return by_reason[static_cast<size_t>(r)]; }
  uint64_t total() const;
  // Reason name -> count for every reason with a non-zero count (for stats messages).
  std::map<std::string, uint64_t> ToMap() const;
};

// What DecodePayload accepts.
struct DecodeOptions {
  // Bodies longer than this are rejected as kOversized without being parsed.
  uint32_t max_body_bytes = 64u << 20;
  // Reject a body that leaves unknown fields after parsing (the usual sign of a
  // different message type on the topic). Turn off only while a schema with new
  // fields is rolled out writers-first.
  bool reject_unknown_fields = true;
};

// Bytes EncodePayload needs for `message`: kWireHeaderBytes + ByteSizeLong().
size_t EncodedSize(const google::protobuf::Message& message);

// Writes the layout above (little endian) into buf[0, capacity). Returns the
// number of bytes written, or 0 when capacity is too small or the message is
// larger than 4 GiB.
uint32_t EncodePayload(const google::protobuf::Message& message, uint8_t* buf, size_t capacity);

// Writes a payload whose length field says `declared_length` but whose body is
// `body` (which may be shorter): lets tests and tools forge truncated or foreign
// payloads. Returns bytes written, or 0 when capacity is too small.
uint32_t EncodeRawPayload(const std::string& body, uint32_t declared_length, uint8_t* buf,
                          size_t capacity);

// Checks and parses a payload into *out (cleared first). Returns kNone when *out
// holds a good message; otherwise why not (*out is then unspecified).
RejectReason DecodePayload(const uint8_t* data, size_t length, const DecodeOptions& options,
                           google::protobuf::Message* out);

}  // namespace col::dds
