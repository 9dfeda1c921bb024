#include "idl/base/main_runner.h"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

namespace col {
namespace {

TEST(ExitCodeFor, FollowsTheStatusCodeOnly) {
  EXPECT_EQ(ExitCodeFor(Status::Ok()), 0);
  EXPECT_EQ(ExitCodeFor(InvalidArgument("--batch 0 must be >= 1")), 2);
  EXPECT_EQ(ExitCodeFor(Cancelled("interrupted")), 130);
  // A message that reads like a usage error does not change the code.
  EXPECT_EQ(ExitCodeFor(NotFound("unknown environment 'nope'")), 1);
  for (const Status& s :
       {NotFound("demos.pb"), FailedPrecondition("spec"), DataLoss("crc"), Unavailable("dds"),
        Internal("x"), DeadlineExceeded("t"), ResourceExhausted("full"), OutOfRange("i"),
        Status(StatusCode::kAlreadyExists, "a")}) {
    EXPECT_EQ(ExitCodeFor(s), 1) << s.ToString();
  }
}

TEST(FlagValueError, MakesANotFoundNameAUsageError) {
  const Status s = FlagValueError(NotFound("unknown environment 'nope'"));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "unknown environment 'nope'");
  EXPECT_EQ(ExitCodeFor(s), 2);
  EXPECT_EQ(FlagValueError(Status::Ok()), Status::Ok());
  EXPECT_EQ(FlagValueError(DataLoss("crc")), DataLoss("crc"));
}

// Invokes RunMain on `args` with one flag and a body returning `result`.
struct Invocation {
  int code = -1;
  bool body_ran = false;
  int value = 0;
};
Invocation Invoke(std::vector<std::string> args, const Status& result) {
  CLI::App app{"test program"};
  Invocation inv;
  app.add_option("--value", inv.value, "a number")->check(CLI::Range(0, 10));
  args.insert(args.begin(), "prog");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  inv.code = RunMain("prog", app, static_cast<int>(argv.size()), argv.data(), [&] {
    inv.body_ran = true;
    return result;
  });
  return inv;
}

TEST(RunMain, RunsTheBodyAfterParsing) {
  const Invocation inv = Invoke({"--value", "3"}, Status::Ok());
  EXPECT_EQ(inv.code, 0);
  EXPECT_TRUE(inv.body_ran);
  EXPECT_EQ(inv.value, 3);
}

TEST(RunMain, HelpIsZeroAndSkipsTheBody) {
  testing::internal::CaptureStdout();
  const Invocation inv = Invoke({"--help"}, Internal("not reached"));
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(inv.code, 0);
  EXPECT_FALSE(inv.body_ran);
  EXPECT_NE(out.find("--value"), std::string::npos) << out;
}

TEST(RunMain, ParseErrorsAreTwoWithCliMessage) {
  testing::internal::CaptureStderr();
  const Invocation bogus = Invoke({"--bogus"}, Status::Ok());
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(bogus.code, 2);
  EXPECT_FALSE(bogus.body_ran);
  EXPECT_NE(err.find("--bogus"), std::string::npos) << err;

  testing::internal::CaptureStderr();
  const Invocation range = Invoke({"--value", "11"}, Status::Ok());
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(range.code, 2);
  EXPECT_FALSE(range.body_ran);
}

TEST(RunMain, BodyStatusBecomesTheExitCodeAndIsPrinted) {
  testing::internal::CaptureStderr();
  const Invocation bad = Invoke({}, InvalidArgument("--seeds: empty"));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(err, "prog: --seeds: empty\n");

  testing::internal::CaptureStderr();
  const Invocation missing = Invoke({}, NotFound("demos.pb: no such file"));
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "prog: demos.pb: no such file\n");
  EXPECT_EQ(missing.code, 1);

  testing::internal::CaptureStderr();
  EXPECT_EQ(Invoke({}, Cancelled("interrupted")).code, 130);
  testing::internal::GetCapturedStderr();

  testing::internal::CaptureStderr();
  EXPECT_EQ(Invoke({}, Status::Ok()).code, 0);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(RunMain, ABodyThatThrowsExitsOneWithAMessageInsteadOfAborting) {
  CLI::App app{"test program"};
  std::vector<char*> argv{const_cast<char*>("prog")};
  testing::internal::CaptureStderr();
  const int oom = RunMain("prog", app, 1, argv.data(), []() -> Status { throw std::bad_alloc(); });
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(oom, 1);
  EXPECT_NE(err.find("prog: out of memory"), std::string::npos) << err;

  testing::internal::CaptureStderr();
  const int fs = RunMain("prog", app, 1, argv.data(), []() -> Status {
    throw std::filesystem::filesystem_error("cannot create directories", "/a/file/below",
                                            std::make_error_code(std::errc::not_a_directory));
  });
  err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(fs, 1);
  EXPECT_NE(err.find("prog: unexpected error: "), std::string::npos) << err;
  EXPECT_NE(err.find("/a/file/below"), std::string::npos) << err;
}

}  // namespace
}  // namespace col
