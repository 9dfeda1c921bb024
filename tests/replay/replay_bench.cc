// Google Benchmark figures of the replay on lander-shaped data (obs 8, action 2).
// Targets (docs/performance.md): inserts >= 5e6 transitions/s in chunks of 64,
// a fixed-ratio batch of 512 <= 20 us, a prioritized batch of 512 from 1e6
// items <= 150 us.
#include <benchmark/benchmark.h>

#include <random>

#include "replay/synthetic.h"
#include "replay/table.h"

namespace col::replay {
namespace {

ReplayTableConfig Config(const char* selector, int64_t capacity) {
  ReplayTableConfig c;
  c.agent_capacity = capacity;
  c.selector.name = selector;
  c.rate_limiter = RateLimiterConfig::MinSize(1);
  return c;
}

std::vector<TransitionChunk> Chunks(uint32_t steps) {
  std::vector<TransitionChunk> chunks;
  for (uint64_t i = 0; i < 64; ++i) chunks.push_back(SyntheticChunk(LanderSpec(), steps, i, 0, i));
  return chunks;
}

// Chunk i of the cycle, as a new episode (the replay rejects a re-sent chunk).
const TransitionChunk& Fresh(std::vector<TransitionChunk>* chunks, uint64_t i) {
  TransitionChunk& c = (*chunks)[i % chunks->size()];
  c.set_episode_id(i);
  return c;
}

std::unique_ptr<ReplayTable> Filled(const char* selector, int64_t items) {
  auto table = std::move(ReplayTable::Create(LanderSpec(), Config(selector, items))).value();
  std::vector<DemoEpisode> demos;
  for (uint64_t i = 0; i < 20; ++i) demos.push_back(SyntheticEpisode(LanderSpec(), 250, 1000 + i));
  COL_CHECK(table->InsertDemoEpisodes(demos).ok());
  auto chunks = Chunks(64);
  for (int64_t done = 0, i = 0; done < items; done += 64, ++i) {
    COL_CHECK(table->InsertChunk(Fresh(&chunks, static_cast<uint64_t>(i))).ok());
  }
  return table;
}

void BM_InsertChunk(benchmark::State& state) {
  const auto steps = static_cast<uint32_t>(state.range(0));
  auto chunks = Chunks(steps);
  auto table =
      std::move(ReplayTable::Create(LanderSpec(),
                                    Config(state.range(1) ? "prioritized" : "fixed_ratio", 500000)))
          .value();
  // Steady state: fill the ring first, so the loop measures inserts that evict.
  size_t i = 0;
  for (int64_t done = 0; done < 500000; done += steps) {
    COL_CHECK(table->InsertChunk(Fresh(&chunks, i++)).ok());
  }
  for (auto _ : state) {
    COL_CHECK(table->InsertChunk(Fresh(&chunks, i++)).ok());
  }
  state.SetItemsProcessed(state.iterations() * steps);
}
BENCHMARK(BM_InsertChunk)
    ->ArgNames({"steps", "per"})
    ->Args({64, 0})
    ->Args({64, 1})
    ->Args({1000, 0});

void BM_SampleFixedRatio(benchmark::State& state) {
  auto table = Filled("fixed_ratio", 500000);
  Batch batch;
  for (auto _ : state) {
    COL_CHECK(table->Sample(static_cast<int>(state.range(0)), false, kWaitForever, &batch).ok());
    benchmark::DoNotOptimize(batch.obs.data());
  }
}
BENCHMARK(BM_SampleFixedRatio)->Arg(512)->Unit(benchmark::kMicrosecond);

void BM_SamplePrioritized(benchmark::State& state) {
  auto table = Filled("prioritized", state.range(0));
  Batch batch;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> td(0.0f, 2.0f);
  std::vector<float> p(512);
  for (int i = 0; i < 200; ++i) {
    COL_CHECK(table->Sample(512, false, kWaitForever, &batch).ok());
    for (float& x : p) x = td(rng);
    COL_CHECK(table->UpdatePriorities(batch.item_id, p).ok());
  }
  for (auto _ : state) {
    COL_CHECK(table->Sample(512, false, kWaitForever, &batch).ok());
    benchmark::DoNotOptimize(batch.obs.data());
  }
}
BENCHMARK(BM_SamplePrioritized)->Arg(1000000)->Unit(benchmark::kMicrosecond);

void BM_UpdatePriorities(benchmark::State& state) {
  auto table = Filled("prioritized", 1000000);
  Batch batch;
  COL_CHECK(table->Sample(512, false, kWaitForever, &batch).ok());
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> td(0.0f, 2.0f);
  std::vector<float> p(512);
  for (auto _ : state) {
    state.PauseTiming();
    COL_CHECK(table->Sample(512, false, kWaitForever, &batch).ok());
    for (float& x : p) x = td(rng);
    state.ResumeTiming();
    COL_CHECK(table->UpdatePriorities(batch.item_id, p).ok());
  }
}
BENCHMARK(BM_UpdatePriorities)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace col::replay
