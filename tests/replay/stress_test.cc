#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/replay/test_util.h"

namespace col::replay {
namespace {

using std::chrono::milliseconds;

// Actors insert, learners sample and update priorities, a monitor reads stats,
// all at once; every batch must stay consistent and every count must add up.
TEST(ReplayStressTest, ConcurrentInsertSampleAndPriorityUpdates) {
  for (const char* selector : {"prioritized", "fixed_ratio"}) {
    SCOPED_TRACE(selector);
    ReplayTableConfig config = testing::OpenConfig(selector, 5000);
    config.rate_limiter = RateLimiterConfig::SampleToInsertRatio(4.0, 500, 4000.0, true);
    auto table = testing::MakeTable(config);
    ASSERT_TRUE(table->InsertDemoEpisodes({testing::IndexedEpisode(200, 0)}).ok());
    constexpr int kActors = 3, kChunks = 300, kSteps = 16;
    std::atomic<int> bad_batches{0}, batches{0};
    std::atomic<bool> actors_done{false};
    std::vector<std::thread> threads;
    for (int a = 0; a < kActors; ++a) {
      threads.emplace_back([&, a] {
        for (int c = 0; c < kChunks; ++c) {
          const uint64_t first = static_cast<uint64_t>((a * kChunks + c) * kSteps);
          const Status st =
              table->InsertChunk(testing::IndexedChunk(kSteps, first, static_cast<uint32_t>(a),
                                                       static_cast<uint64_t>(c)),
                                 milliseconds(60000));
          if (!st.ok()) ADD_FAILURE() << st.ToString();
        }
      });
    }
    for (int l = 0; l < 2; ++l) {
      threads.emplace_back([&] {
        Batch batch;
        while (!actors_done.load()) {
          const Status st = table->Sample(64, false, milliseconds(50), &batch);
          if (st.code() == StatusCode::kDeadlineExceeded) continue;
          if (!st.ok()) {
            ++bad_batches;
            break;
          }
          ++batches;
          for (int r = 0; r < batch.size; ++r) {
            const auto i = static_cast<size_t>(r);
            const float index = batch.obs[i * 8];
            const float expected = batch.buffer[i] == BUFFER_EXPERT ? -(index + 1) : index;
            if (batch.reward[i] != expected || batch.next_obs[i * 8] != index + 0.5f) ++bad_batches;
          }
          std::vector<float> p(batch.item_id.size(), 0.5f);
          if (!table->UpdatePriorities(batch.item_id, p).ok()) ++bad_batches;
        }
      });
    }
    threads.emplace_back([&] {
      while (!actors_done.load()) {
        const ReplayStats s = table->Stats();
        if (s.agent_size() > 5000) ++bad_batches;
        std::this_thread::sleep_for(milliseconds(1));
      }
    });
    for (int a = 0; a < kActors; ++a) threads[static_cast<size_t>(a)].join();
    actors_done = true;
    for (size_t t = kActors; t < threads.size(); ++t) threads[t].join();
    EXPECT_EQ(bad_batches.load(), 0);
    const ReplayStats s = table->Stats();
    EXPECT_EQ(s.inserts_total(), static_cast<uint64_t>(kActors * kChunks * kSteps));
    EXPECT_EQ(s.agent_size(), 5000u);
    EXPECT_EQ(s.evicted_total(), s.inserts_total() - 5000u);
    EXPECT_EQ(s.batches_served(), static_cast<uint64_t>(batches.load()));
    EXPECT_EQ(s.samples_total(), 64u * s.batches_served());
    EXPECT_EQ(s.chunk_sequence_gaps(), 0u);
    EXPECT_GT(batches.load(), 0);
  }
}

}  // namespace
}  // namespace col::replay
