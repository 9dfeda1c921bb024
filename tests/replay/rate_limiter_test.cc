#include "replay/rate_limiter.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/replay/test_util.h"

namespace col::replay {
namespace {

using std::chrono::milliseconds;
using testing::IndexedChunk;

constexpr milliseconds kLong{60000};  // generous: only a broken release waits this long

// Waits (bounded) until `table` has the given number of blocked calls.
void AwaitWaiters(const ReplayTable& table, int samplers, int inserters) {
  for (int i = 0; i < 60000; ++i) {
    const auto w = table.Waiting();
    if (w.samplers == samplers && w.inserters == inserters) return;
    std::this_thread::sleep_for(milliseconds(1));
  }
  FAIL() << "waiters never reached " << samplers << "/" << inserters;
}

TEST(RateLimiterTest, MinSizeThenRatioBand) {
  // spi 2, min size 10, error buffer 6: diff must stay in [20 - 6, inf).
  RateLimiter limiter(RateLimiterConfig::SampleToInsertRatio(2.0, 10, 6.0, false));
  EXPECT_NE(limiter.CheckSample(1).message().find("needs 10"), std::string::npos);
  limiter.Inserted(9);
  EXPECT_FALSE(limiter.CheckSample(1).ok());
  limiter.Inserted(1);  // diff 20
  EXPECT_TRUE(limiter.CheckSample(6).ok());
  EXPECT_FALSE(limiter.CheckSample(7).ok());
  limiter.Sampled(6);  // diff 14
  const Status ahead = limiter.CheckSample(1);
  EXPECT_EQ(ahead.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(ahead.message().find("needs 1 more inserts"), std::string::npos) << ahead.message();
  EXPECT_TRUE(limiter.CheckInsert(1'000'000).ok());  // inserts never blocked without max_diff
  limiter.Inserted(1);                               // diff 16
  EXPECT_TRUE(limiter.CheckSample(2).ok());
}

TEST(RateLimiterTest, InsertsBlockOnlyWithAFiniteMaxDiff) {
  RateLimiter limiter(RateLimiterConfig::SampleToInsertRatio(1.0, 2, 4.0, true));  // [-2, 6]
  EXPECT_TRUE(limiter.CheckInsert(2).ok());
  limiter.Inserted(6);  // diff 6
  EXPECT_NE(limiter.CheckInsert(1).message().find("actors are ahead"), std::string::npos);
  limiter.Sampled(1);
  EXPECT_TRUE(limiter.CheckInsert(64).ok());  // a chunk goes in when its first row fits
  EXPECT_EQ(limiter.CheckBatchFits(8).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(limiter.CheckBatchFits(7).ok());
}

TEST(RateLimiterTest, InsertCreditIsExactlyWhatCheckInsertAdmits) {
  // spi 2, min size 10, error buffer 6: diff within [14, 26].
  RateLimiter limiter(RateLimiterConfig::SampleToInsertRatio(2.0, 10, 6.0, true));
  EXPECT_EQ(*limiter.CreditCapacity(), 6);
  // Inserts the credit one by one: every one is admitted, the next one is not.
  auto drain = [&] {
    const int64_t credit = *limiter.InsertCredit();
    for (int64_t i = 0; i < credit; ++i) {
      EXPECT_TRUE(limiter.CheckInsert(1).ok()) << i << " of " << credit;
      limiter.Inserted(1);
    }
    EXPECT_FALSE(limiter.CheckInsert(1).ok()) << "after " << credit;
    EXPECT_EQ(*limiter.InsertCredit(), 0);
    return credit;
  };
  EXPECT_EQ(drain(), 13);  // 10 below the min size, then diff 20 -> 26
  limiter.Sampled(5);      // diff 21: two more inserts fit (23, 25)
  EXPECT_EQ(drain(), 2);
  limiter.Sampled(14);  // diff 11, below the band: more credit than the capacity
  EXPECT_EQ(drain(), 7);
  EXPECT_FALSE(
      RateLimiter(RateLimiterConfig::SampleToInsertRatio(2.0, 10, 6.0, false)).InsertCredit());
}

TEST(RateLimiterTest, BadConfigsAreRefused) {
  RateLimiterConfig c;
  c.samples_per_insert = 0;
  EXPECT_NE(ValidateRateLimiterConfig(c).message().find("samples_per_insert"), std::string::npos);
  c = RateLimiterConfig();
  c.max_diff = c.min_diff - 1;
  EXPECT_FALSE(ValidateRateLimiterConfig(c).ok());
  c = RateLimiterConfig();
  c.min_size_to_sample = -1;
  EXPECT_FALSE(ValidateRateLimiterConfig(c).ok());
  EXPECT_TRUE(ValidateRateLimiterConfig(RateLimiterConfig()).ok());
}

TEST(TableRateLimiterTest, SampleTimesOutWithAReasonAndIsReleasedByInserts) {
  ReplayTableConfig config = testing::OpenConfig("fixed_ratio", 1000);
  config.rate_limiter.min_size_to_sample = 100;
  auto table = testing::MakeTable(config);
  ASSERT_TRUE(table->InsertDemoEpisodes({testing::IndexedEpisode(10, 0)}).ok());
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(50, 0)).ok());
  const auto timed_out = table->Sample(8, false, milliseconds(20));
  ASSERT_EQ(timed_out.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(timed_out.status().message().find("50 agent transitions inserted, sampling needs 100"),
            std::string::npos)
      << timed_out.status().message();

  Result<Batch> result = Status(StatusCode::kInternal, "not run");
  std::thread sampler([&] { result = table->Sample(8, false, kLong); });
  AwaitWaiters(*table, 1, 0);
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(49, 50)).ok());
  EXPECT_EQ(table->Stats().batches_served(), 0u);  // 99 < 100: still held
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(1, 99)).ok());
  sampler.join();
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->CountExpert(), 2);
  const ReplayStats stats = table->Stats();
  EXPECT_EQ(stats.batches_served(), 1u);
  EXPECT_GT(stats.rate_limiter_wait_s(), 0.0);
  // Expert-only (pre-training) batches are not rate limited.
  auto table2 = testing::MakeTable(config);
  ASSERT_TRUE(table2->InsertDemoEpisodes({testing::IndexedEpisode(10, 0)}).ok());
  EXPECT_TRUE(table2->Sample(512, true, milliseconds(0)).ok());
}

TEST(TableRateLimiterTest, LearnerWaitsForTheRatio) {
  ReplayTableConfig config = testing::OpenConfig("uniform", 1000);
  config.rate_limiter = RateLimiterConfig::SampleToInsertRatio(1.0, 10, 8.0, false);  // [2, inf)
  auto table = testing::MakeTable(config);
  ASSERT_TRUE(table->InsertChunk(IndexedChunk(10, 0)).ok());   // diff 10
  ASSERT_TRUE(table->Sample(8, false, milliseconds(0)).ok());  // diff 2
  const auto ahead = table->Sample(8, false, milliseconds(0));
  EXPECT_EQ(ahead.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(ahead.status().message().find("learner is ahead"), std::string::npos);

  std::atomic<int> served{0};
  std::thread sampler([&] {
    for (int i = 0; i < 3; ++i) {
      if (table->Sample(8, false, kLong).ok()) ++served;
    }
  });
  for (int round = 1; round <= 3; ++round) {
    AwaitWaiters(*table, 1, 0);
    ASSERT_TRUE(table->InsertChunk(IndexedChunk(7, 100 * round)).ok());  // one short
    EXPECT_EQ(served.load(), round - 1);
    ASSERT_TRUE(table->InsertChunk(IndexedChunk(1, 100 * round + 7)).ok());
    for (int i = 0; i < 60000 && served.load() < round; ++i) {
      std::this_thread::sleep_for(milliseconds(1));
    }
    EXPECT_EQ(served.load(), round);
  }
  sampler.join();
  EXPECT_EQ(table->Stats().samples_total(), 32u);
}

TEST(TableRateLimiterTest, InsertsBlockWhenAskedAndAreReleasedBySamples) {
  ReplayTableConfig config = testing::OpenConfig("uniform", 1000);
  config.rate_limiter = RateLimiterConfig::SampleToInsertRatio(1.0, 2, 4.0, true);  // [-2, 6]
  auto table = testing::MakeTable(config);
  for (uint64_t i = 0; i < 6; ++i) ASSERT_TRUE(table->InsertChunk(IndexedChunk(1, i)).ok());
  const Status held = table->InsertChunk(IndexedChunk(1, 6), milliseconds(10));
  EXPECT_EQ(held.code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(held.message().find("actors are ahead"), std::string::npos) << held.message();

  Status inserted = Internal("not run");
  std::thread actor([&] { inserted = table->InsertChunk(IndexedChunk(1, 6), kLong); });
  AwaitWaiters(*table, 0, 1);
  EXPECT_EQ(table->Stats().inserts_total(), 6u);
  ASSERT_TRUE(table->Sample(1, false, milliseconds(0)).ok());
  actor.join();
  EXPECT_TRUE(inserted.ok()) << inserted.ToString();
  EXPECT_EQ(table->Stats().inserts_total(), 7u);
  EXPECT_GT(table->InsertWaitSeconds(), 0.0);
  // A batch the band can never admit is refused at once, not after a timeout.
  EXPECT_EQ(table->Sample(8, false, kLong).status().code(), StatusCode::kInvalidArgument);
}

TEST(TableRateLimiterTest, CloseWakesBlockedCallsWithCancelled) {
  auto table = testing::MakeTable(testing::OpenConfig("fixed_ratio", 100));
  Result<Batch> result = Status(StatusCode::kInternal, "not run");
  std::thread sampler([&] { result = table->Sample(8, false, kLong); });
  AwaitWaiters(*table, 1, 0);
  table->Close();
  sampler.join();
  EXPECT_EQ(result.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(table->InsertChunk(IndexedChunk(1, 0)).code(), StatusCode::kCancelled);
}

}  // namespace
}  // namespace col::replay
