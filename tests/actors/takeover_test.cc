// The takeover rules (actors/takeover.h) without DDS or a clock: one holder at
// a time and a clear refusal for the second pilot, release by the holder only,
// control back to the policy when the holder falls silent or its max_steps are
// done, heartbeats keeping a pilot alive, and the holder's actions checked,
// ordered and clipped.
#include "actors/takeover.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace col::actors {
namespace {

using std::chrono::milliseconds;
using Clock = Takeover::Clock;

EnvironmentSpec Spec() {
  EnvironmentSpec s;
  s.name = "lunar-lander-continuous";
  s.obs_dim = 8;
  s.action_dim = 2;
  s.action_low = {-1, -1};
  s.action_high = {1, 1};
  s.max_episode_steps = 1000;
  return s;
}

class TakeoverTest : public ::testing::Test {
 protected:
  PilotCommand Command(const std::string& pilot, PilotCommandKind kind,
                       std::vector<float> action = {}, uint32_t max_steps = 0) {
    PilotCommand c;
    c.set_pilot(pilot);
    c.set_target("col-actor/0");
    c.set_kind(kind);
    c.set_sequence(++sequence_[pilot]);
    c.set_send_time_ns(1000 + sequence_[pilot]);
    for (float v : action) c.add_action(v);
    c.set_max_steps(max_steps);
    return c;
  }
  void Send(const std::string& pilot, PilotCommandKind kind, std::vector<float> action = {},
            uint32_t max_steps = 0) {
    t_.Handle(Command(pilot, kind, std::move(action), max_steps), now_);
  }
  // The one reply pending, for `pilot`.
  PilotReply OnlyReply(const std::string& pilot) {
    std::vector<PilotReply> r = t_.TakeReplies();
    EXPECT_EQ(r.size(), 1u);
    if (r.empty()) return PilotReply();
    EXPECT_EQ(r.back().pilot(), pilot);
    return r.back();
  }

  Takeover t_{"col-actor/0", Spec(), TakeoverConfig{.pilot_timeout = milliseconds(500)}};
  Clock::time_point now_ = Clock::time_point() + std::chrono::hours(1);
  std::map<std::string, uint64_t> sequence_;
};

TEST_F(TakeoverTest, WatchingIsSharedControlIsNotAndTheSecondPilotIsToldWhoHoldsIt) {
  Send("alice", PILOT_WATCH);
  EXPECT_TRUE(OnlyReply("alice").accepted());
  EXPECT_TRUE(t_.watched());
  EXPECT_FALSE(t_.held());
  Send("alice", PILOT_TAKE_CONTROL, {0.5f, 0.0f}, 0);
  EXPECT_TRUE(OnlyReply("alice").accepted());
  EXPECT_EQ(t_.holder(), "alice");
  ASSERT_NE(t_.action(), nullptr);
  EXPECT_TRUE(t_.action()->fresh);

  Send("bob", PILOT_TAKE_CONTROL, {0.0f, 0.0f});
  const PilotReply refused = OnlyReply("bob");
  EXPECT_FALSE(refused.accepted());
  EXPECT_NE(refused.message().find("held by pilot alice"), std::string::npos) << refused.message();
  EXPECT_EQ(t_.holder(), "alice");
  // Bob still watches (the take-over implied a watch); his actions are ignored.
  EXPECT_EQ(t_.watchers(), (std::vector<std::string>{"alice", "bob"}));
  Send("bob", PILOT_ACTION, {-1.0f, -1.0f});
  EXPECT_FLOAT_EQ(t_.action()->values[0], 0.5f);
  EXPECT_EQ(t_.refusals(), 1u);
  EXPECT_EQ(t_.ignored(), 1u);
  EXPECT_EQ(t_.takeovers(), 1u);
}

TEST_F(TakeoverTest, OnlyTheHolderGivesControlBack) {
  Send("alice", PILOT_TAKE_CONTROL);
  t_.TakeReplies();
  EXPECT_EQ(t_.action(), nullptr) << "no action yet: the policy drives";
  Send("bob", PILOT_RELEASE);
  EXPECT_FALSE(OnlyReply("bob").accepted());
  EXPECT_TRUE(t_.held());
  Send("alice", PILOT_RELEASE);
  const PilotReply back = OnlyReply("alice");
  EXPECT_TRUE(back.accepted());
  EXPECT_NE(back.message().find("control back to the policy"), std::string::npos);
  EXPECT_FALSE(t_.held());
  EXPECT_EQ(t_.holder(), "");
  EXPECT_TRUE(t_.watched()) << "the pilot keeps watching after giving control back";
  // Now bob may take it.
  Send("bob", PILOT_TAKE_CONTROL);
  EXPECT_TRUE(OnlyReply("bob").accepted());
  EXPECT_EQ(t_.holder(), "bob");
}

TEST_F(TakeoverTest, ASilentHolderLosesControlAfterTheTimeoutAndHeartbeatsKeepItAlive) {
  Send("alice", PILOT_TAKE_CONTROL, {0.1f, 0.1f});
  t_.TakeReplies();
  // Heartbeats every 400 ms keep the hold for 2 s.
  for (int i = 0; i < 5; ++i) {
    now_ += milliseconds(400);
    t_.Expire(now_);
    ASSERT_TRUE(t_.held()) << i;
    Send("alice", PILOT_HEARTBEAT);
  }
  EXPECT_TRUE(t_.TakeReplies().empty());
  now_ += milliseconds(499);
  t_.Expire(now_);
  EXPECT_TRUE(t_.held());
  now_ += milliseconds(2);
  t_.Expire(now_);
  EXPECT_FALSE(t_.held());
  EXPECT_FALSE(t_.watched()) << "a silent pilot stops watching too";
  const PilotReply news = OnlyReply("alice");
  EXPECT_EQ(news.sequence(), 0u) << "news, not an answer";
  EXPECT_NE(news.message().find("no command or heartbeat from the pilot for 501 ms"),
            std::string::npos)
      << news.message();
  EXPECT_EQ(t_.timeouts(), 1u);
  // A late action from the pilot does not take control back.
  Send("alice", PILOT_ACTION, {0.2f, 0.2f});
  EXPECT_FALSE(t_.held());
  EXPECT_EQ(t_.action(), nullptr);
}

TEST_F(TakeoverTest, ASilentWatcherIsDroppedWithoutNews) {
  Send("alice", PILOT_WATCH);
  t_.TakeReplies();
  now_ += milliseconds(600);
  t_.Expire(now_);
  EXPECT_FALSE(t_.watched());
  EXPECT_TRUE(t_.TakeReplies().empty());
  EXPECT_EQ(t_.timeouts(), 0u);
}

TEST_F(TakeoverTest, ControlGoesBackAfterMaxStepsPilotSteps) {
  Send("alice", PILOT_TAKE_CONTROL, {0.3f, 0.0f}, 3);
  t_.TakeReplies();
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(t_.held()) << i;
    ASSERT_NE(t_.action(), nullptr);
    t_.PilotStepped();
    if (i < 2) {
      EXPECT_FALSE(t_.action()->fresh) << "applied once, then held";
      EXPECT_EQ(t_.hold_steps(), static_cast<uint32_t>(i + 1));
    }
  }
  EXPECT_FALSE(t_.held());
  const PilotReply back = OnlyReply("alice");
  EXPECT_NE(back.message().find("after 3 pilot steps"), std::string::npos) << back.message();
  EXPECT_NE(back.message().find("its 3 steps are done"), std::string::npos) << back.message();
}

TEST_F(TakeoverTest, TheHoldersActionsAreCheckedOrderedAndClipped) {
  Send("alice", PILOT_TAKE_CONTROL);
  t_.TakeReplies();
  Send("alice", PILOT_ACTION, {0.5f});
  PilotReply r = OnlyReply("alice");
  EXPECT_FALSE(r.accepted());
  EXPECT_NE(r.message().find("action has 1 values, env lunar-lander-continuous takes 2"),
            std::string::npos)
      << r.message();
  Send("alice", PILOT_ACTION, {std::numeric_limits<float>::quiet_NaN(), 0.0f});
  EXPECT_FALSE(OnlyReply("alice").accepted());
  EXPECT_EQ(t_.action(), nullptr);

  Send("alice", PILOT_ACTION, {3.0f, -0.25f});
  EXPECT_TRUE(t_.TakeReplies().empty());
  ASSERT_NE(t_.action(), nullptr);
  EXPECT_FLOAT_EQ(t_.action()->values[0], 1.0f) << "clipped to the bound";
  EXPECT_FLOAT_EQ(t_.action()->values[1], -0.25f);
  EXPECT_EQ(t_.action()->send_time_ns, 1000u + t_.action()->sequence);

  // A command that arrives late (an older sequence) does not replace a newer action.
  PilotCommand old = Command("alice", PILOT_ACTION, {0.0f, 0.0f});
  old.set_sequence(1);
  t_.Handle(old, now_);
  EXPECT_FALSE(OnlyReply("alice").accepted());
  EXPECT_FLOAT_EQ(t_.action()->values[1], -0.25f);
}

TEST_F(TakeoverTest, UnwatchingGivesControlBackAndWatchersAreBounded) {
  Takeover small("col-actor/0", Spec(), TakeoverConfig{.max_watchers = 2});
  for (const char* p : {"a", "b", "c"}) {
    small.Handle(Command(p, PILOT_WATCH), now_);
  }
  std::vector<PilotReply> r = small.TakeReplies();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_TRUE(r[0].accepted() && r[1].accepted());
  EXPECT_FALSE(r[2].accepted());
  EXPECT_NE(r[2].message().find("2 pilots watching already"), std::string::npos);

  small.Handle(Command("a", PILOT_TAKE_CONTROL), now_);
  small.Handle(Command("a", PILOT_UNWATCH), now_);
  EXPECT_FALSE(small.held());
  EXPECT_EQ(small.watchers(), (std::vector<std::string>{"b"}));
}

TEST_F(TakeoverTest, CommandsWithoutAPilotOrAKindAreIgnored) {
  t_.Handle(Command("", PILOT_TAKE_CONTROL), now_);
  t_.Handle(Command("alice", PILOT_UNSPECIFIED), now_);
  Send("alice", PILOT_HEARTBEAT);  // from a pilot that is not watching
  EXPECT_FALSE(t_.watched());
  EXPECT_TRUE(t_.TakeReplies().empty());
  EXPECT_EQ(t_.ignored(), 3u);
}

}  // namespace
}  // namespace col::actors
