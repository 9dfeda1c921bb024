// The DDS type support (ProtoType over idl/dds/wire.h) carries every message of
// idl/proto unchanged, and the decoder rejects bad payloads by reason.
#include "idl/dds/wire.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "idl/dds/proto_type.h"
#include "idl/dds/topics.h"
#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/control.pb.h"
#include "idl/proto/credit.pb.h"
#include "idl/proto/demos.pb.h"
#include "idl/proto/pilot.pb.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/spec.pb.h"
#include "idl/proto/stats.pb.h"
#include "idl/proto/transitions.pb.h"
#include "idl/proto/weights.pb.h"

namespace col::dds {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// Sets every field of `m` to a non-default value (repeated fields and maps get
// three entries), recursing into sub-messages up to `depth`.
void Fill(Message* m, int depth, int salt) {
  const Descriptor* d = m->GetDescriptor();
  const Reflection* r = m->GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    if (f->containing_oneof() != nullptr && f->index_in_oneof() != 0) continue;
    const int n = f->is_repeated() ? 3 : 1;
    for (int k = 0; k < n; ++k) {
      const int v = salt + 7 * i + k + 1;
      switch (f->cpp_type()) {
        case FieldDescriptor::CPPTYPE_INT32:
          f->is_repeated() ? r->AddInt32(m, f, -v) : r->SetInt32(m, f, -v);
          break;
        case FieldDescriptor::CPPTYPE_INT64:
          f->is_repeated() ? r->AddInt64(m, f, -v * 1000003LL) : r->SetInt64(m, f, -v * 1000003LL);
          break;
        case FieldDescriptor::CPPTYPE_UINT32:
          f->is_repeated() ? r->AddUInt32(m, f, v) : r->SetUInt32(m, f, v);
          break;
        case FieldDescriptor::CPPTYPE_UINT64:
          f->is_repeated() ? r->AddUInt64(m, f, v * 0x100000001ULL)
                           : r->SetUInt64(m, f, v * 0x100000001ULL);
          break;
        case FieldDescriptor::CPPTYPE_DOUBLE:
          f->is_repeated() ? r->AddDouble(m, f, v * 0.25) : r->SetDouble(m, f, v * 0.25);
          break;
        case FieldDescriptor::CPPTYPE_FLOAT:
          f->is_repeated() ? r->AddFloat(m, f, v * -0.5f) : r->SetFloat(m, f, v * -0.5f);
          break;
        case FieldDescriptor::CPPTYPE_BOOL:
          f->is_repeated() ? r->AddBool(m, f, k % 2 == 0) : r->SetBool(m, f, true);
          break;
        case FieldDescriptor::CPPTYPE_ENUM: {
          const auto* e = f->enum_type();
          const auto* value = e->value(e->value_count() - 1 - (k % e->value_count()));
          f->is_repeated() ? r->AddEnum(m, f, value) : r->SetEnum(m, f, value);
          break;
        }
        case FieldDescriptor::CPPTYPE_STRING: {
          std::string s = f->name() + "-" + std::to_string(v);
          if (f->type() == FieldDescriptor::TYPE_BYTES) s += std::string("\0\xff", 2);
          f->is_repeated() ? r->AddString(m, f, s) : r->SetString(m, f, s);
          break;
        }
        case FieldDescriptor::CPPTYPE_MESSAGE:
          if (depth > 0) {
            Message* sub = f->is_repeated() ? r->AddMessage(m, f) : r->MutableMessage(m, f);
            Fill(sub, depth - 1, v * 31);
          }
          break;
      }
    }
  }
}

std::vector<const Descriptor*> AllMessageTypes() {
  const google::protobuf::FileDescriptor* files[] = {
      EnvSpec::descriptor()->file(),        TransitionChunk::descriptor()->file(),
      WeightSnapshot::descriptor()->file(), SampleRequest::descriptor()->file(),
      DemoEpisode::descriptor()->file(),    Stats::descriptor()->file(),
      Control::descriptor()->file(),        CheckpointEnvelope::descriptor()->file(),
  };
  std::vector<const Descriptor*> out;
  for (const auto* file : files) {
    for (int i = 0; i < file->message_type_count(); ++i) out.push_back(file->message_type(i));
  }
  return out;
}

std::unique_ptr<Message> NewMessage(const Descriptor* d) {
  return std::unique_ptr<Message>(
      google::protobuf::MessageFactory::generated_factory()->GetPrototype(d)->New());
}

// Serializes `in` through ProtoType into a payload of exactly the provider's size.
std::unique_ptr<eprosima::fastrtps::rtps::SerializedPayload_t> Serialize(ProtoType& type,
                                                                         const Message& in) {
  ProtoSample sample;
  sample.in = &in;
  const uint32_t size = type.getSerializedSizeProvider(&sample)();
  auto payload = std::make_unique<eprosima::fastrtps::rtps::SerializedPayload_t>(size);
  EXPECT_TRUE(type.serialize(&sample, payload.get()));
  EXPECT_EQ(payload->length, size);
  return payload;
}

TEST(ProtoTypeTest, EveryMessageTypeRoundTripsUnchanged) {
  const auto types = AllMessageTypes();
  ASSERT_GE(types.size(), 20u);  // guards against an empty descriptor walk
  for (const Descriptor* d : types) {
    SCOPED_TRACE(d->full_name());
    auto in = NewMessage(d);
    Fill(in.get(), 3, 0);
    ASSERT_GT(in->ByteSizeLong(), 0u);
    ProtoType type_for(*google::protobuf::MessageFactory::generated_factory()->GetPrototype(d), 64);
    auto payload = Serialize(type_for, *in);

    auto* out_sample = static_cast<ProtoSample*>(type_for.createData());
    ASSERT_TRUE(type_for.deserialize(payload.get(), out_sample));
    EXPECT_EQ(out_sample->reject, RejectReason::kNone);
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(*in, *out_sample->out))
        << out_sample->out->ShortDebugString();
    EXPECT_EQ(out_sample->out->ByteSizeLong(), in->ByteSizeLong());
    type_for.deleteData(out_sample);
  }
}

TEST(ProtoTypeTest, TypeNameAndUnboundedness) {
  ProtoType type(TransitionChunk::default_instance(), 4096);
  EXPECT_STREQ(type.getName(), "col::TransitionChunk");
  EXPECT_FALSE(type.is_bounded());
  EXPECT_FALSE(type.is_plain());
  EXPECT_EQ(type.m_typeSize, 4096u);
}

TEST(ProtoTypeTest, SerializeFailsCleanlyWhenBufferTooSmall) {
  ProtoType type(WeightSnapshot::default_instance(), 64);
  WeightSnapshot w;
  w.add_tensors()->mutable_data()->Resize(1000, 1.0f);
  ProtoSample sample;
  sample.in = &w;
  const uint32_t size = type.getSerializedSizeProvider(&sample)();
  EXPECT_EQ(size, w.ByteSizeLong() + kWireHeaderBytes);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size - 1);
  EXPECT_FALSE(type.serialize(&sample, &payload));
  EXPECT_EQ(payload.length, 0u);
}

TEST(ProtoTypeTest, LayoutIsCdrLittleEndianLengthThenProtobuf) {
  EpisodeSummary e;
  e.set_actor_id(5);
  const std::string body = e.SerializeAsString();
  std::vector<uint8_t> buf(EncodedSize(e));
  ASSERT_EQ(EncodePayload(e, buf.data(), buf.size()), buf.size());
  EXPECT_EQ(buf[0], 0x00);
  EXPECT_EQ(buf[1], 0x01);
  EXPECT_EQ(buf[4], body.size());
  EXPECT_EQ(std::string(buf.begin() + 8, buf.end()), body);
}

class DecodeTest : public ::testing::Test {
 protected:
  std::vector<uint8_t> Raw(const std::string& body, uint32_t declared) {
    std::vector<uint8_t> buf(kWireHeaderBytes + body.size());
    EXPECT_GT(EncodeRawPayload(body, declared, buf.data(), buf.size()), 0u);
    return buf;
  }
  TransitionChunk GoodChunk() {
    TransitionChunk c;
    c.set_actor_id(2);
    c.set_num_steps(64);
    c.mutable_env()->set_obs_dim(8);
    for (int i = 0; i < 512; ++i) c.add_obs(0.01f * i);
    c.set_sequence(99);
    return c;
  }
  DecodeOptions options_;
  TransitionChunk out_;
};

TEST_F(DecodeTest, GoodPayloadDecodes) {
  const std::string body = GoodChunk().SerializeAsString();
  auto buf = Raw(body, body.size());
  EXPECT_EQ(DecodePayload(buf.data(), buf.size(), options_, &out_), RejectReason::kNone);
  EXPECT_EQ(out_.sequence(), 99u);
}

TEST_F(DecodeTest, BigEndianHeaderIsAccepted) {
  const std::string body = GoodChunk().SerializeAsString();
  auto buf = Raw(body, body.size());
  buf[1] = 0x00;
  const uint32_t n = body.size();
  buf[4] = n >> 24;
  buf[5] = n >> 16;
  buf[6] = n >> 8;
  buf[7] = n;
  EXPECT_EQ(DecodePayload(buf.data(), buf.size(), options_, &out_), RejectReason::kNone);
}

TEST_F(DecodeTest, ShortBodyIsTruncated) {
  const std::string body = GoodChunk().SerializeAsString();
  auto buf = Raw(body.substr(0, body.size() / 2), body.size());
  EXPECT_EQ(DecodePayload(buf.data(), buf.size(), options_, &out_), RejectReason::kTruncated);
}

TEST_F(DecodeTest, CutProtobufIsMalformed) {
  const std::string body = GoodChunk().SerializeAsString();
  const std::string cut = body.substr(0, body.size() / 2);  // inside the packed obs field
  auto buf = Raw(cut, cut.size());
  EXPECT_EQ(DecodePayload(buf.data(), buf.size(), options_, &out_), RejectReason::kMalformed);
}

TEST_F(DecodeTest, BadHeaderIsMalformed) {
  const std::string body = GoodChunk().SerializeAsString();
  auto buf = Raw(body, body.size());
  buf[1] = 0x07;
  EXPECT_EQ(DecodePayload(buf.data(), buf.size(), options_, &out_), RejectReason::kMalformed);
  EXPECT_EQ(DecodePayload(buf.data(), 5, options_, &out_), RejectReason::kMalformed);
}

TEST_F(DecodeTest, OverLimitIsOversizedEvenWhenIntact) {
  const std::string body = GoodChunk().SerializeAsString();
  auto buf = Raw(body, body.size());
  options_.max_body_bytes = body.size() - 1;
  EXPECT_EQ(DecodePayload(buf.data(), buf.size(), options_, &out_), RejectReason::kOversized);
  options_.max_body_bytes = body.size();
  EXPECT_EQ(DecodePayload(buf.data(), buf.size(), options_, &out_), RejectReason::kNone);
}

TEST_F(DecodeTest, OtherMessageTypeIsWrongType) {
  WeightSnapshot w;
  w.set_version(3);
  w.set_architecture("mlp");
  w.add_tensors()->add_data(1.0f);
  const std::string body = w.SerializeAsString();
  auto buf = Raw(body, body.size());
  EXPECT_EQ(DecodePayload(buf.data(), buf.size(), options_, &out_), RejectReason::kWrongType);
  options_.reject_unknown_fields = false;
  EXPECT_EQ(DecodePayload(buf.data(), buf.size(), options_, &out_), RejectReason::kNone);
}

TEST(RejectCountsTest, TotalsAndNames) {
  RejectCounts c;
  c.by_reason[static_cast<size_t>(RejectReason::kTruncated)] = 2;
  c.by_reason[static_cast<size_t>(RejectReason::kWrongType)] = 1;
  EXPECT_EQ(c.total(), 3u);
  EXPECT_EQ(c[RejectReason::kTruncated], 2u);
  auto m = c.ToMap();
  EXPECT_EQ(m.size(), 2u);
  EXPECT_EQ(m["truncated"], 2u);
  EXPECT_EQ(m["wrong_type"], 1u);
}

TEST(TopicsTest, TableIsConsistent) {
  // Links credit.pb's and pilot.pb's descriptors into this binary (no other code
  // here uses them).
  ASSERT_NE(InsertCredit::descriptor(), nullptr);
  ASSERT_NE(PilotCommand::descriptor(), nullptr);
  std::set<std::string_view> names;
  for (const TopicSpec& t : AllTopics()) {
    SCOPED_TRACE(std::string(t.name));
    EXPECT_TRUE(names.insert(t.name).second) << "duplicate topic name";
    EXPECT_TRUE(t.name.starts_with("col/"));
    EXPECT_NE(google::protobuf::DescriptorPool::generated_pool()->FindMessageTypeByName(
                  std::string(t.message_type)),
              nullptr)
        << "unknown message type " << t.message_type;
    EXPECT_GE(t.qos.max_samples, t.qos.depth);
    EXPECT_GT(t.qos.max_payload_bytes, 0u);
  }
  EXPECT_EQ(names.size(), 12u);
  EXPECT_EQ(kWeights.spec.qos.durability, Durability::kTransientLocal);
  EXPECT_EQ(kWeights.spec.qos.depth, 1);
  EXPECT_EQ(kTransitions.spec.qos.history, HistoryKind::kKeepAll);
}

}  // namespace
}  // namespace col::dds
