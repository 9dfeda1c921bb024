// The finiteness checks the learner's publish and checkpoint paths and the
// actors' weight loading rely on.
#include "learner/nn/finite.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace col::learner::nn {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(FiniteTest, SnapshotNamesTheTensorAndIndex) {
  WeightSnapshot w;
  Tensor* t = w.add_tensors();
  t->set_name("actor/0/w");
  t->add_data(1.0f);
  EXPECT_TRUE(CheckFinite(w).ok());
  t->add_data(kNaN);
  const Status s = CheckFinite(w);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("actor/0/w"), std::string::npos) << s.ToString();
  EXPECT_NE(s.message().find("index 1"), std::string::npos) << s.ToString();
  t->set_data(1, 0.5f);
  w.add_action_log_std(-kInf);
  EXPECT_FALSE(CheckFinite(w).ok());
}

TEST(FiniteTest, CheckpointChecksEveryNetworkAndAdamMoment) {
  LearnerCheckpoint ck;
  for (WeightSnapshot* w : {ck.mutable_actor(), ck.mutable_critic(), ck.mutable_actor_target(),
                            ck.mutable_critic_target()}) {
    Tensor* t = w->add_tensors();
    t->set_name("net/0/w");
    t->add_data(0.25f);
  }
  for (AdamState* a : {ck.mutable_actor_adam(), ck.mutable_critic_adam()}) {
    a->add_m()->add_data(0.0f);
    a->add_v()->add_data(0.0f);
  }
  ASSERT_TRUE(CheckFinite(ck).ok());
  // Each place a NaN can hide is found on its own.
  for (int where = 0; where < 6; ++where) {
    LearnerCheckpoint bad = ck;
    Tensor* t = where == 0   ? bad.mutable_actor()->mutable_tensors(0)
                : where == 1 ? bad.mutable_critic()->mutable_tensors(0)
                : where == 2 ? bad.mutable_actor_target()->mutable_tensors(0)
                : where == 3 ? bad.mutable_critic_target()->mutable_tensors(0)
                : where == 4 ? bad.mutable_actor_adam()->mutable_m(0)
                             : bad.mutable_critic_adam()->mutable_v(0);
    t->set_data(0, where % 2 ? kInf : kNaN);
    EXPECT_FALSE(CheckFinite(bad).ok()) << "place " << where;
  }
  EXPECT_NE(CheckFinite([&] {
              LearnerCheckpoint bad = ck;
              bad.mutable_critic_adam()->mutable_v(0)->set_data(0, kNaN);
              return bad;
            }())
                .message()
                .find("critic Adam second moment"),
            std::string::npos);
}

}  // namespace
}  // namespace col::learner::nn
