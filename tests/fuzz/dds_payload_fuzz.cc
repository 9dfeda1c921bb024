// libFuzzer target: the DDS payload decoder (idl/dds/wire.h DecodePayload), the
// path every sample a col reader takes goes through (ProtoType::deserialize),
// for the message type of every topic. The first input byte picks the topic
// (modulo the number of topics), the rest is the payload as received, decoded
// with that topic's reader limits (size limit, unknown fields rejected). An
// accepted message is re-encoded and decoded again: it must round-trip.
#include <google/protobuf/message.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "idl/dds/topics.h"
#include "idl/dds/wire.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/credit.pb.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
#include "idl/proto/weights.pb.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

using google::protobuf::Message;

struct TopicCase {
  const Message* prototype;
  uint32_t max_body_bytes;  // the topic's reader limit
};

template <typename T>
TopicCase Case(const col::dds::Topic<T>& topic) {
  return {&T::default_instance(), topic.spec.qos.max_payload_bytes};
}

const std::vector<TopicCase>& Cases() {
  namespace d = col::dds;
  static const auto* cases = new std::vector<TopicCase>{
      Case(d::kTransitions),    Case(d::kEpisodes),      Case(d::kWeights),
      Case(d::kSampleRequests), Case(d::kSampleBatches), Case(d::kPriorities),
      Case(d::kDemonstrations), Case(d::kStats),         Case(d::kControl),
      Case(d::kInsertCredit)};
  return *cases;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  col::fuzz::QuietLogging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const TopicCase& c = Cases()[data[0] % Cases().size()];
  col::dds::DecodeOptions options;
  options.max_body_bytes = c.max_body_bytes;
  std::unique_ptr<Message> message(c.prototype->New());
  if (col::dds::DecodePayload(data + 1, size - 1, options, message.get()) !=
      col::dds::RejectReason::kNone) {
    return 0;
  }
  std::vector<uint8_t> again(col::dds::EncodedSize(*message));
  if (col::dds::EncodePayload(*message, again.data(), again.size()) != again.size()) std::abort();
  std::unique_ptr<Message> copy(c.prototype->New());
  if (col::dds::DecodePayload(again.data(), again.size(), options, copy.get()) !=
      col::dds::RejectReason::kNone) {
    std::abort();
  }
  return 0;
}
