// The service toolkit's rules that need no DDS domain: which Control addresses a
// process (idl/dds/control.h) and when a stats report is due (StatsPeriod).
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "idl/dds/control.h"
#include "idl/dds/stats_publisher.h"

namespace col::dds {
namespace {

Control Make(ControlCommand command, const std::string& target, const std::string& sender = "") {
  Control k;
  k.set_command(command);
  k.set_target(target);
  k.set_sender(sender);
  return k;
}

TEST(RoleOf, IsTheAddressBeforeTheId) {
  EXPECT_EQ(RoleOf("col-actor/3"), "col-actor");
  EXPECT_EQ(RoleOf("col-replay"), "col-replay");
  EXPECT_EQ(RoleOf(""), "");
}

TEST(Addresses, EmptyTargetIsEveryProcess) {
  const Control k = Make(CONTROL_SHUTDOWN, "", "col-launch");
  for (const char* self : {"col-replay", "col-learner", "col-actor/0", "col-actor/1000"}) {
    EXPECT_TRUE(Addresses(k, self)) << self;
  }
}

TEST(Addresses, TargetIsTheRoleOrTheExactAddress) {
  EXPECT_TRUE(Addresses(Make(CONTROL_PAUSE, "col-replay"), "col-replay"));
  EXPECT_FALSE(Addresses(Make(CONTROL_PAUSE, "col-replay"), "col-learner"));
  // The role addresses every process of it; an id only its own.
  EXPECT_TRUE(Addresses(Make(CONTROL_PAUSE, "col-actor"), "col-actor/3"));
  EXPECT_TRUE(Addresses(Make(CONTROL_PAUSE, "col-actor/3"), "col-actor/3"));
  EXPECT_FALSE(Addresses(Make(CONTROL_PAUSE, "col-actor/4"), "col-actor/3"));
  EXPECT_FALSE(Addresses(Make(CONTROL_PAUSE, "col-actor/3"), "col-actor/30"));
  EXPECT_FALSE(Addresses(Make(CONTROL_PAUSE, "col-actor/3/x"), "col-actor/3"));
  EXPECT_FALSE(Addresses(Make(CONTROL_PAUSE, "col-actor"), "col-replay"));
  // A role is not a prefix match.
  EXPECT_FALSE(Addresses(Make(CONTROL_PAUSE, "col"), "col-actor/3"));
  EXPECT_FALSE(Addresses(Make(CONTROL_PAUSE, "col-actor/3"), "col-actor"));
}

TEST(Addresses, NeverItsOwnMessage) {
  // The learner's end-of-budget broadcast comes back to it on col/control.
  const Control own = Make(CONTROL_SHUTDOWN, "", "col-learner");
  EXPECT_FALSE(Addresses(own, "col-learner"));
  EXPECT_TRUE(Addresses(own, "col-replay"));
  EXPECT_TRUE(Addresses(own, "col-actor/0"));
  EXPECT_FALSE(Addresses(Make(CONTROL_SHUTDOWN, "col-actor/2", "col-actor/2"), "col-actor/2"));
}

constexpr const char* kLauncher = "01.0f.aa.aa.00.00.00.00.01.00.00.00";
constexpr const char* kStranger = "01.0f.bb.bb.00.00.00.00.01.00.00.00";

Received<Control> From(const std::string& participant, Control k) {
  return Received<Control>{std::move(k), WriterId{participant, "00.00.01.03"}};
}

TEST(IsShutdownFor, NeedsTheShutdownCommand) {
  const std::vector<std::string> any;
  auto shutdown = [&](Control k, const char* self) {
    return IsShutdownFor(From(kStranger, std::move(k)), self, any);
  };
  EXPECT_TRUE(shutdown(Make(CONTROL_SHUTDOWN, "col-replay", "col-launch"), "col-replay"));
  EXPECT_FALSE(shutdown(Make(CONTROL_PAUSE, "col-replay", "col-launch"), "col-replay"));
  EXPECT_FALSE(shutdown(Make(CONTROL_SHUTDOWN, "col-learner", "col-launch"), "col-replay"));
  EXPECT_FALSE(shutdown(Make(CONTROL_SHUTDOWN, "", "col-learner"), "col-learner"));
}

TEST(Addresses, OnlyFromATrustedParticipantWhenOneIsConfigured) {
  const std::vector<std::string> launcher = {kLauncher};
  const Control k = Make(CONTROL_SHUTDOWN, "", "col-launch");
  EXPECT_TRUE(Addresses(k, "col-replay", kLauncher, launcher));
  // The name in the message is the sender's claim; the writer's participant decides.
  EXPECT_FALSE(Addresses(k, "col-replay", kStranger, launcher));
  EXPECT_TRUE(Addresses(k, "col-replay", kStranger, {}));
  EXPECT_TRUE(Addresses(k, "col-replay", kStranger, {kLauncher, kStranger}));
  // Trust does not widen the address rule.
  EXPECT_FALSE(Addresses(Make(CONTROL_SHUTDOWN, "col-learner"), "col-replay", kLauncher, launcher));
  EXPECT_TRUE(IsShutdownFor(From(kLauncher, k), "col-actor/2", launcher));
  EXPECT_FALSE(IsShutdownFor(From(kStranger, k), "col-actor/2", launcher));
}

using std::chrono::milliseconds;

TEST(StatsPeriod, DueOncePerPeriodWithTheIntervalSinceTheLast) {
  const StatsPeriod::Clock::time_point t0{};
  StatsPeriod p(2.0, t0);
  EXPECT_FALSE(p.Due(t0).has_value());
  EXPECT_FALSE(p.Due(t0 + milliseconds(1999)).has_value());
  ASSERT_TRUE(p.Due(t0 + milliseconds(2000)).has_value());
  // The next interval starts at the report, not at a multiple of the period.
  EXPECT_FALSE(p.Due(t0 + milliseconds(3999)).has_value());
  const auto late = p.Due(t0 + milliseconds(4500));
  ASSERT_TRUE(late.has_value());
  EXPECT_DOUBLE_EQ(*late, 2.5);
  EXPECT_FALSE(p.Due(t0 + milliseconds(6000)).has_value());
  EXPECT_TRUE(p.Due(t0 + milliseconds(6500)).has_value());
}

TEST(StatsPeriod, RestartReportsNowAndStartsTheNextInterval) {
  const StatsPeriod::Clock::time_point t0{};
  StatsPeriod p(1.0, t0);
  EXPECT_DOUBLE_EQ(p.Restart(t0 + milliseconds(400)), 0.4);
  EXPECT_FALSE(p.Due(t0 + milliseconds(1300)).has_value());
  const auto due = p.Due(t0 + milliseconds(1400));
  ASSERT_TRUE(due.has_value());
  EXPECT_DOUBLE_EQ(*due, 1.0);
  EXPECT_DOUBLE_EQ(p.period_s(), 1.0);
}

TEST(StatsPeriodDeathTest, RefusesANonPositivePeriod) {
  EXPECT_DEATH(StatsPeriod(0.0), "period_s");
}

}  // namespace
}  // namespace col::dds
