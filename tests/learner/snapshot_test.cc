#include "learner/nn/snapshot.h"

#include <gtest/gtest.h>

#include <random>

#include "learner/nn/policy.h"

namespace col::learner::nn {
namespace {

MlpSpec ActorSpec(int hidden = 16) {
  return MlpSpec{8, {hidden, hidden}, 2, Activation::kElu, Activation::kTanh};
}

Mlp InitializedMlp(const MlpSpec& spec, uint64_t seed) {
  Mlp mlp(spec);
  std::mt19937_64 rng(seed);
  mlp.Initialize(rng);
  return mlp;
}

TEST(SnapshotTest, RoundTripIsExact) {
  const Mlp mlp = InitializedMlp(ActorSpec(), 1);
  const WeightSnapshot snap = ToSnapshot(mlp, "actor");
  EXPECT_EQ(snap.architecture(), "mlp 8-16-16-2 elu tanh");
  ASSERT_EQ(snap.tensors_size(), 6);
  EXPECT_EQ(snap.tensors(0).name(), "actor/0/w");
  EXPECT_EQ(snap.tensors(0).shape(0), 16u);
  EXPECT_EQ(snap.tensors(0).shape(1), 8u);
  // Row-major: element (1, 0) is at index in_dim.
  EXPECT_EQ(snap.tensors(0).data(8), mlp.params().w[0](1, 0));
  EXPECT_EQ(snap.tensors(5).name(), "actor/2/b");

  WeightSnapshot wire;
  ASSERT_TRUE(wire.ParseFromString(snap.SerializeAsString()));
  Mlp loaded(ActorSpec());
  ASSERT_TRUE(FromSnapshot(wire, "actor", &loaded).ok());
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(loaded.params().w[k], mlp.params().w[k]);
    EXPECT_EQ(loaded.params().b[k], mlp.params().b[k]);
  }
}

TEST(SnapshotTest, RefusesAnotherArchitecture) {
  const WeightSnapshot snap = ToSnapshot(InitializedMlp(ActorSpec(16), 1), "actor");
  Mlp other(ActorSpec(32));
  const Status s = FromSnapshot(snap, "actor", &other);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("mlp 8-16-16-2 elu tanh"), std::string::npos) << s.ToString();
  EXPECT_NE(s.message().find("mlp 8-32-32-2 elu tanh"), std::string::npos) << s.ToString();
  EXPECT_EQ(other.params().w[0].squaredNorm(), 0.0f);  // unchanged
}

TEST(SnapshotTest, RefusesMissingOrMisshapenTensorsWithoutPartialLoad) {
  WeightSnapshot snap = ToSnapshot(InitializedMlp(ActorSpec(), 1), "actor");
  Mlp target(ActorSpec());

  WeightSnapshot missing = snap;
  missing.mutable_tensors()->RemoveLast();
  Status s = FromSnapshot(missing, "actor", &target);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("actor/2/b"), std::string::npos) << s.ToString();

  WeightSnapshot misshapen = snap;
  misshapen.mutable_tensors(2)->mutable_data()->RemoveLast();
  s = FromSnapshot(misshapen, "actor", &target);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("actor/1/w"), std::string::npos) << s.ToString();
  EXPECT_EQ(target.params().w[0].squaredNorm(), 0.0f);

  s = FromSnapshot(snap, "critic", &target);  // names are per network
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
}

TEST(PolicyNetworkTest, ActsLikeTheMlpAndReloads) {
  const MlpSpec spec = ActorSpec();
  const Mlp mlp = InitializedMlp(spec, 2);
  auto policy = PolicyNetwork::FromSnapshot(ToSnapshot(mlp, "actor"));
  ASSERT_TRUE(policy.ok()) << policy.status().ToString();
  EXPECT_EQ((*policy)->obs_dim(), 8);
  EXPECT_EQ((*policy)->action_dim(), 2);
  std::vector<float> obs{0.1f, -0.2f, 0.3f, 1.0f, -1.0f, 0.5f, 0.0f, 1.0f};
  float action[2], expected[2];
  std::vector<float> scratch(static_cast<size_t>(mlp.ScratchSize()));
  mlp.ForwardOne(obs.data(), nullptr, expected, scratch.data());
  (*policy)->Act(obs, action);
  EXPECT_FLOAT_EQ(action[0], expected[0]);
  EXPECT_FLOAT_EQ(action[1], expected[1]);

  const Mlp newer = InitializedMlp(spec, 3);
  ASSERT_TRUE((*policy)->Load(ToSnapshot(newer, "actor")).ok());
  newer.ForwardOne(obs.data(), nullptr, expected, scratch.data());
  (*policy)->Act(obs, action);
  EXPECT_FLOAT_EQ(action[0], expected[0]);

  EXPECT_FALSE((*policy)->Load(ToSnapshot(InitializedMlp(ActorSpec(32), 1), "actor")).ok());
}

TEST(PolicyNetworkTest, RefusesCriticsAndGarbage) {
  MlpSpec critic{8, {16}, 1, Activation::kElu, Activation::kIdentity, 2, 1};
  EXPECT_FALSE(PolicyNetwork::FromSnapshot(ToSnapshot(Mlp(critic), "actor")).ok());
  WeightSnapshot garbage;
  garbage.set_architecture("mlp 8-x-2 elu tanh");
  const auto r = PolicyNetwork::FromSnapshot(garbage);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("mlp 8-x-2"), std::string::npos);
}

// Found reading the path weight_snapshot_fuzz covers (docs/fuzzing.md): a snapshot of a few bytes
// whose architecture asks for a 10^9-wide layer made PolicyNetwork allocate it (bad_alloc, the
// actor's exit) before its tensors were looked at.
TEST(PolicyNetworkTest, RefusesAnArchitectureLargerThanItsTensorsBeforeAllocating) {
  WeightSnapshot snap;
  snap.set_architecture("mlp 8-1000000000-2 elu tanh");
  auto refused = PolicyNetwork::FromSnapshot(snap);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("needs more than the 0 values"), std::string::npos)
      << refused.status().ToString();

  // A real snapshot loads; with its last tensor (2 biases) left out it falls short.
  WeightSnapshot real = ToSnapshot(InitializedMlp(ActorSpec(), 1), "actor");
  EXPECT_TRUE(PolicyNetwork::FromSnapshot(real).ok());
  real.mutable_tensors()->RemoveLast();
  auto missing = PolicyNetwork::FromSnapshot(real);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("needs more than the 448 values"), std::string::npos)
      << missing.status().ToString();
}

TEST(ArchitectureTest, ParsesWhatSpecsPrint) {
  for (const MlpSpec& spec :
       {ActorSpec(), MlpSpec{8, {400, 300}, 1, Activation::kRelu, Activation::kIdentity, 2, 1},
        MlpSpec{3, {}, 1, Activation::kTanh, Activation::kIdentity, 1, 0}}) {
    const auto parsed = ParseArchitecture(spec.Architecture());
    ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
    EXPECT_EQ(parsed->Architecture(), spec.Architecture());
  }
  EXPECT_FALSE(ParseArchitecture("cnn 8-2 elu tanh").ok());
  EXPECT_FALSE(ParseArchitecture("mlp 8-2 elu sigmoid").ok());
  EXPECT_FALSE(ParseArchitecture("mlp 8-2 elu tanh side 2@5").ok());
}

}  // namespace
}  // namespace col::learner::nn
