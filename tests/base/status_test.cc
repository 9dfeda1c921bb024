#include "idl/base/status.h"

#include <gtest/gtest.h>

namespace col {
namespace {

Result<int> Half(int x) {
  if (x % 2 != 0) return InvalidArgument("odd value " + std::to_string(x));
  return x / 2;
}

Result<int> Quarter(int x) {
  COL_ASSIGN_OR_RETURN(int h, Half(x));
  COL_ASSIGN_OR_RETURN(int q, Half(h));
  return q;
}

Status NeedsEven(int x) {
  COL_RETURN_IF_ERROR(Half(x).status());
  return Status::Ok();
}

TEST(StatusTest, OkAndErrorsCarryCodeAndMessage) {
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_EQ(Status::Ok().ToString(), "OK");
  Status s = DataLoss("demo file truncated after episode 3");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_EQ(s.ToString(), "DATA_LOSS: demo file truncated after episode 3");
  EXPECT_EQ(s.WithContext("demos.pb").message(), "demos.pb: demo file truncated after episode 3");
  EXPECT_EQ(Status::Ok().WithContext("x"), Status::Ok());
}

TEST(StatusTest, ResultPropagatesThroughMacros) {
  auto q = Quarter(12);
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(*q, 3);
  auto bad = Quarter(6);  // 6 -> 3 -> odd
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "odd value 3");
  EXPECT_TRUE(NeedsEven(4).ok());
  EXPECT_EQ(NeedsEven(5).code(), StatusCode::kInvalidArgument);
}

TEST(StatusTest, EveryCodeHasAName) {
  for (int c = 0; c <= static_cast<int>(StatusCode::kInternal); ++c) {
    EXPECT_STRNE(StatusCodeName(static_cast<StatusCode>(c)), "UNKNOWN") << c;
  }
}

TEST(CheckDeathTest, FailedCheckAborts) {
  EXPECT_DEATH(COL_CHECK_MSG(1 + 1 == 3, "arithmetic"),
               "COL_CHECK failed: 1 \\+ 1 == 3: arithmetic");
}

}  // namespace
}  // namespace col
