// The schemas serialise and parse back unchanged (the DDS type support's own
// round trip is tested under tests/dds).
#include <gtest/gtest.h>

#include "idl/proto/checkpoint.pb.h"
#include "idl/proto/transitions.pb.h"

namespace col {
namespace {

TEST(ProtoRoundTrip, TransitionChunkPackedFieldsSurvive) {
  TransitionChunk c;
  c.set_actor_id(3);
  c.mutable_env()->set_name("lunar-lander-continuous");
  c.mutable_env()->set_obs_dim(8);
  c.mutable_env()->set_action_dim(2);
  c.set_num_steps(2);
  for (int i = 0; i < 16; ++i) c.add_obs(0.5f * i);
  c.add_terminal(false);
  c.add_terminal(true);
  std::string bytes = c.SerializeAsString();
  TransitionChunk back;
  ASSERT_TRUE(back.ParseFromString(bytes));
  EXPECT_EQ(back.SerializeAsString(), bytes);
  EXPECT_EQ(back.obs_size(), 16);
  EXPECT_FLOAT_EQ(back.obs(15), 7.5f);
  EXPECT_TRUE(back.terminal(1));
  EXPECT_EQ(back.env().name(), "lunar-lander-continuous");
}

TEST(ProtoRoundTrip, TruncatedBytesDoNotParse) {
  CheckpointEnvelope e;
  e.set_format("col.replay.v1");
  e.set_payload(std::string(1000, 'x'));
  std::string bytes = e.SerializeAsString();
  CheckpointEnvelope back;
  EXPECT_FALSE(back.ParseFromString(bytes.substr(0, bytes.size() / 2)));
}

}  // namespace
}  // namespace col
