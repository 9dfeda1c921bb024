#include "replay/tools/bench.h"

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include <spdlog/spdlog.h>

#include "replay/synthetic.h"
#include "replay/table.h"

namespace col::replay {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

ReplayTableConfig TableConfig(const BenchConfig& b, const std::string& selector, int64_t capacity) {
  ReplayTableConfig c;
  c.agent_capacity = capacity;
  c.selector.name = selector;
  c.rate_limiter = RateLimiterConfig::MinSize(1);
  c.seed = b.seed;
  return c;
}

// Fills a table with `items` agent transitions (and 20 demo episodes of 250 steps).
Status Fill(ReplayTable* table, const std::vector<TransitionChunk>& chunks, int64_t items) {
  std::vector<DemoEpisode> demos;
  for (uint64_t i = 0; i < 20; ++i) demos.push_back(SyntheticEpisode(table->env(), 250, 1000 + i));
  COL_RETURN_IF_ERROR(table->InsertDemoEpisodes(demos));
  for (int64_t done = 0, i = 0; done < items; done += chunks[0].num_steps(), ++i) {
    COL_RETURN_IF_ERROR(table->InsertChunk(chunks[static_cast<size_t>(i) % chunks.size()]));
  }
  return Status::Ok();
}

}  // namespace

Result<BenchResult> RunBench(const BenchConfig& b) {
  if (b.runs <= 0 || b.iterations <= 0 || b.chunk_steps == 0 || b.batch_size <= 0) {
    return InvalidArgument("bench: runs, iterations, chunk_steps and batch_size must be positive");
  }
  const EnvSpec env = LanderSpec();
  std::vector<TransitionChunk> chunks;
  for (uint64_t i = 0; i < 64; ++i) {
    chunks.push_back(SyntheticChunk(env, b.chunk_steps, b.seed + i, 0, i));
  }
  BenchResult r;

  std::vector<double> insert;
  for (int run = 0; run < b.runs; ++run) {
    COL_ASSIGN_OR_RETURN(auto table,
                         ReplayTable::Create(env, TableConfig(b, "fixed_ratio", 500000)));
    const auto start = Clock::now();
    for (int64_t done = 0, i = 0; done < b.insert_transitions; done += b.chunk_steps, ++i) {
      COL_RETURN_IF_ERROR(table->InsertChunk(chunks[static_cast<size_t>(i) % chunks.size()]));
    }
    insert.push_back(static_cast<double>(b.insert_transitions) / Seconds(start));
    spdlog::info("insert run {}: {:.3g} transitions/s", run, insert.back());
  }
  r.insert_per_s = Median(insert);

  {
    COL_ASSIGN_OR_RETURN(auto table, ReplayTable::Create(env, TableConfig(b, "fixed_ratio",
                                                                          b.fixed_ratio_items)));
    COL_RETURN_IF_ERROR(Fill(table.get(), chunks, b.fixed_ratio_items));
    Batch batch;
    std::vector<double> us;
    for (int run = 0; run < b.runs; ++run) {
      const auto start = Clock::now();
      for (int i = 0; i < b.iterations; ++i) {
        COL_RETURN_IF_ERROR(table->Sample(b.batch_size, false, kWaitForever, &batch));
      }
      us.push_back(Seconds(start) * 1e6 / b.iterations);
      spdlog::info("fixed_ratio sample run {}: {:.2f} us per batch of {}", run, us.back(),
                   b.batch_size);
    }
    r.sample512_us = Median(us);
  }

  {
    COL_ASSIGN_OR_RETURN(auto table,
                         ReplayTable::Create(env, TableConfig(b, "prioritized", b.per_items)));
    COL_RETURN_IF_ERROR(Fill(table.get(), chunks, b.per_items));
    Batch batch;
    std::mt19937_64 rng(b.seed);
    std::uniform_real_distribution<float> td(0.0f, 2.0f);
    std::vector<float> priorities(static_cast<size_t>(b.batch_size));
    // Spread the priorities first, so the tree is not uniform.
    for (int i = 0; i < 200; ++i) {
      COL_RETURN_IF_ERROR(table->Sample(b.batch_size, false, kWaitForever, &batch));
      for (float& p : priorities) p = td(rng);
      COL_RETURN_IF_ERROR(table->UpdatePriorities(batch.item_id, priorities));
    }
    std::vector<double> sample_us, update_us;
    for (int run = 0; run < b.runs; ++run) {
      double sample_s = 0.0, update_s = 0.0;
      for (int i = 0; i < b.iterations; ++i) {
        auto start = Clock::now();
        COL_RETURN_IF_ERROR(table->Sample(b.batch_size, false, kWaitForever, &batch));
        sample_s += Seconds(start);
        for (float& p : priorities) p = td(rng);
        start = Clock::now();
        COL_RETURN_IF_ERROR(table->UpdatePriorities(batch.item_id, priorities));
        update_s += Seconds(start);
      }
      sample_us.push_back(sample_s * 1e6 / b.iterations);
      update_us.push_back(update_s * 1e6 / b.iterations);
      spdlog::info("prioritized run {}: sample {:.2f} us, update {:.2f} us (batch {}, {} items)",
                   run, sample_us.back(), update_us.back(), b.batch_size, b.per_items);
    }
    r.per_sample512_us = Median(sample_us);
    r.per_update512_us = Median(update_us);
  }
  return r;
}

}  // namespace col::replay
