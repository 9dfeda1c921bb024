#include "replay/tools/bench.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

#include "replay/checkpoint.h"
#include "replay/synthetic.h"
#include "replay/table.h"

namespace col::replay {

namespace {

using Clock = std::chrono::steady_clock;

// Wall or thread-CPU seconds since construction.
class Stopwatch {
 public:
  explicit Stopwatch(bool cpu) : cpu_(cpu), start_(Now()) {}
  double Seconds() const { return Now() - start_; }

 private:
  double Now() const {
    if (!cpu_) return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  const bool cpu_;
  const double start_;
};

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

// Chunk i of the cycle, as a new episode (the replay rejects a re-sent chunk).
const TransitionChunk& Fresh(std::vector<TransitionChunk>* chunks, uint64_t i) {
  TransitionChunk& c = (*chunks)[i % chunks->size()];
  c.set_episode_id(i);
  return c;
}

// Fills a table with `items` agent transitions (and 20 demo episodes of 250 steps).
// Episode ids continue from *episode.
Status Fill(ReplayTable* table, std::vector<TransitionChunk>* chunks, int64_t items,
            uint64_t* episode) {
  std::vector<DemoEpisode> demos;
  for (uint64_t i = 0; i < 20; ++i) demos.push_back(SyntheticEpisode(table->env(), 250, 1000 + i));
  COL_RETURN_IF_ERROR(table->InsertDemoEpisodes(demos));
  for (int64_t done = 0; done < items; done += (*chunks)[0].num_steps()) {
    COL_RETURN_IF_ERROR(table->InsertChunk(Fresh(chunks, (*episode)++)));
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
  uint64_t episode = 0;

  std::vector<double> insert;
  {
    // Steady state: the ring is full, so every insert also evicts.
    COL_ASSIGN_OR_RETURN(
        auto table, ReplayTable::Create(env, TableConfig(b, "fixed_ratio", b.fixed_ratio_items)));
    COL_RETURN_IF_ERROR(Fill(table.get(), &chunks, b.fixed_ratio_items, &episode));
    for (int run = 0; run < b.runs; ++run) {
      const Stopwatch watch(b.cpu_time);
      for (int64_t done = 0; done < b.insert_transitions; done += b.chunk_steps) {
        COL_RETURN_IF_ERROR(table->InsertChunk(Fresh(&chunks, episode++)));
      }
      insert.push_back(static_cast<double>(b.insert_transitions) / watch.Seconds());
      spdlog::info("insert run {}: {:.3g} transitions/s (chunks of {}, full ring of {})", run,
                   insert.back(), b.chunk_steps, b.fixed_ratio_items);
    }
  }
  r.insert_per_s = Median(insert);

  {
    COL_ASSIGN_OR_RETURN(
        auto table, ReplayTable::Create(env, TableConfig(b, "fixed_ratio", b.fixed_ratio_items)));
    COL_RETURN_IF_ERROR(Fill(table.get(), &chunks, b.fixed_ratio_items, &episode));
    Batch batch;
    std::vector<double> us;
    for (int run = 0; run < b.runs; ++run) {
      const Stopwatch watch(b.cpu_time);
      for (int i = 0; i < b.iterations; ++i) {
        COL_RETURN_IF_ERROR(table->Sample(b.batch_size, false, kWaitForever, &batch));
      }
      us.push_back(watch.Seconds() * 1e6 / b.iterations);
      spdlog::info("fixed_ratio sample run {}: {:.2f} us per batch of {}", run, us.back(),
                   b.batch_size);
    }
    r.sample512_us = Median(us);
    if (!b.checkpoint_dir.empty()) {
      const Stopwatch copy(b.cpu_time);
      const ReplayCheckpoint state = table->ToCheckpoint();
      r.to_checkpoint_s = copy.Seconds();
      const std::string path =
          b.checkpoint_dir + "/col_replay_bench_" + std::to_string(::getpid()) + ".ckpt";
      const Stopwatch save(false);
      COL_RETURN_IF_ERROR(SaveCheckpoint(*table, path));
      r.save_checkpoint_s = save.Seconds();
      std::remove(path.c_str());
      spdlog::info("checkpoint of {} items: ToCheckpoint {:.3f} s, SaveCheckpoint {:.3f} s wall",
                   table->Sizes().agent + table->Sizes().expert, r.to_checkpoint_s,
                   r.save_checkpoint_s);
    }
  }

  {
    COL_ASSIGN_OR_RETURN(auto table,
                         ReplayTable::Create(env, TableConfig(b, "prioritized", b.per_items)));
    COL_RETURN_IF_ERROR(Fill(table.get(), &chunks, b.per_items, &episode));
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
        const Stopwatch sample_watch(b.cpu_time);
        COL_RETURN_IF_ERROR(table->Sample(b.batch_size, false, kWaitForever, &batch));
        sample_s += sample_watch.Seconds();
        for (float& p : priorities) p = td(rng);
        const Stopwatch update_watch(b.cpu_time);
        COL_RETURN_IF_ERROR(table->UpdatePriorities(batch.item_id, priorities));
        update_s += update_watch.Seconds();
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
