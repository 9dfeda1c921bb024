#include "idl/base/log.h"

#include <gtest/gtest.h>

#include <thread>

namespace col {
namespace {

TEST(LogTest, SetupAcceptsKnownLevelsAndRejectsOthers) {
  EXPECT_TRUE(SetupLogging("log_test", "debug").ok());
  EXPECT_TRUE(SetupLogging("log_test", "off").ok());
  Status bad = SetupLogging("log_test", "loud");
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("loud"), std::string::npos);
  EXPECT_TRUE(SetupLogging("log_test", "info").ok());
}

TEST(EveryPeriodTest, LimitsPerKeyAndCountsSuppressed) {
  EveryPeriod limiter(std::chrono::milliseconds(50));
  uint64_t suppressed = 99;
  EXPECT_TRUE(limiter.ShouldLog("obs_dim", &suppressed));
  EXPECT_EQ(suppressed, 0u);
  EXPECT_FALSE(limiter.ShouldLog("obs_dim"));
  EXPECT_FALSE(limiter.ShouldLog("obs_dim"));
  EXPECT_TRUE(limiter.ShouldLog("non_finite"));  // other keys are independent
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  EXPECT_TRUE(limiter.ShouldLog("obs_dim", &suppressed));
  EXPECT_EQ(suppressed, 2u);
}

}  // namespace
}  // namespace col
