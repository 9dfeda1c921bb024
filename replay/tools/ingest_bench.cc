#include "replay/tools/ingest_bench.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "idl/base/signals.h"
#include "idl/base/subprocess.h"
#include "idl/core/batch.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"
#include "idl/proto/stats.pb.h"
#include "replay/synthetic.h"

extern char** environ;

namespace col::replay {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

// A child process with stdout sent to a file. Killed (SIGKILL, by its pid) and
// reaped if it is still running when this object goes.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& stdout_path) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  void Signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  // Waits (bounded) for the exit; the exit status (128 + signal when killed by
  // one), or -1 when still running after `budget`.
  int Wait(seconds budget) {
    if (pid_ <= 0) return -1;
    const std::optional<int> code = WaitForExit(pid_, budget);
    if (code) pid_ = -1;
    return code.value_or(-1);
  }

 private:
  pid_t pid_ = -1;
};

std::string SelfPath() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

// The DDS flags every child gets, so all processes meet on one private domain.
// With --security ROOT (make-credentials.sh --bench's folder) each child gets its
// role's identity, ROOT/<identity> (the sampler bench-sampler: it also seeds
// demonstrations), and the driver reads stats as the launcher.
std::vector<std::string> DdsArgs(const dds::ParticipantConfig& c, int domain,
                                 const std::string& identity) {
  std::vector<std::string> a = {"--dds-profile", c.profile, "--dds-domain", std::to_string(domain)};
  if (!c.profile_file.empty()) {
    a.push_back("--dds-profile-file");
    a.push_back(c.profile_file);
  }
  if (!c.security_dir.empty()) {
    a.push_back("--security");
    a.push_back(c.security_dir + "/" + identity);
  }
  return a;
}

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The value of `key=` in the file's text, or nullopt.
std::optional<uint64_t> ReadCounter(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string word;
  while (in >> word) {
    if (word.rfind(key + "=", 0) == 0) return std::stoull(word.substr(key.size() + 1));
  }
  return std::nullopt;
}

// The next col-replay stats message before `deadline`.
std::optional<ReplayStats> NextReplayStats(dds::Reader<Stats>& reader, Clock::time_point deadline,
                                           double* wall_time) {
  while (Clock::now() < deadline) {
    auto got = reader.WaitTake(milliseconds(100));
    if (!got.ok()) return std::nullopt;
    for (const Stats& s : *got) {
      if (s.source() == "col-replay" && s.has_replay()) {
        *wall_time = s.wall_time();
        return s.replay();
      }
    }
  }
  return std::nullopt;
}

// User + system CPU seconds a process has used (all threads), from /proc; 0 if gone.
double ProcessCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t paren = text.rfind(')');  // the command name may hold spaces
  if (paren == std::string::npos) return 0.0;
  std::istringstream fields(text.substr(paren + 2));
  std::string field;
  double ticks = 0.0;
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i == 14 || i == 15) ticks += std::stod(field);  // utime, stime
  }
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

uint64_t RejectedTotal(const ReplayStats& s) {
  uint64_t n = 0;
  for (const auto& [reason, count] : s.rejected()) n += count;
  return n;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct RunResult {
  double ingest_per_s = 0.0;
  double batches_per_s = 0.0;
  double replay_cpu_us_per_chunk = 0.0;
  double publisher_cpu_us_per_chunk = 0.0;
};

Result<RunResult> RunOnce(const IngestBenchConfig& c, int domain, int run,
                          const std::filesystem::path& dir) {
  dds::ParticipantConfig pc = c.dds;
  pc.domain_id = domain;
  pc.name = "col-replay-bench-ingest";
  if (!c.dds.security_dir.empty()) pc.security_dir = c.dds.security_dir + "/launcher";
  COL_ASSIGN_OR_RETURN(auto participant, dds::Participant::Create(pc));
  COL_ASSIGN_OR_RETURN(auto stats, dds::Reader<Stats>::Create(*participant, dds::kStats));
  const std::string self = SelfPath();
  const std::vector<std::string> head = {self, "--log-level", "warn"};

  Child replay(Concat(Concat(head, {"serve", "--env", "lunar-lander-continuous", "--agent-capacity",
                                    std::to_string(c.agent_capacity), "--no-ratio", "--min-size",
                                    "1000", "--stats-seconds", "0.5"}),
                      DdsArgs(c.dds, domain, "replay")),
               (dir / "replay.out").string());
  if (!replay.started()) return Internal("bench-ingest: could not start " + self + " serve");
  double wall = 0.0;
  if (!NextReplayStats(stats, Clock::now() + seconds(30), &wall)) {
    return Unavailable("bench-ingest: col-replay serve sent no stats within 30 s (domain " +
                       std::to_string(domain) + ")");
  }

  const std::vector<std::string> role =
      Concat(head, {"bench-ingest", "--chunk", std::to_string(c.chunk_steps)});
  Child sampler(
      Concat(Concat(role, {"--role", "sampler", "--batch-size", std::to_string(c.batch_size),
                           "--batches-per-s", std::to_string(c.batches_per_s)}),
             DdsArgs(c.dds, domain, "bench-sampler")),
      (dir / "sampler.out").string());
  std::vector<std::unique_ptr<Child>> publishers;
  for (int i = 0; i < c.publishers; ++i) {
    publishers.push_back(std::make_unique<Child>(
        Concat(Concat(role, {"--role", "publisher", "--actor-id", std::to_string(i + 1)}),
               DdsArgs(c.dds, domain, "actor-" + std::to_string(i))),
        (dir / ("publisher" + std::to_string(i) + ".out")).string()));
    if (!publishers.back()->started()) return Internal("bench-ingest: could not start a publisher");
  }
  if (!sampler.started()) return Internal("bench-ingest: could not start the sampler");

  // Warm up from the first accepted transition, then measure one window.
  std::optional<ReplayStats> s;
  const auto give_up = Clock::now() + seconds(60);
  while ((s = NextReplayStats(stats, give_up, &wall)) && s->inserts_total() == 0) {
  }
  if (!s) return Unavailable("bench-ingest: the replay accepted no transition within 60 s");
  const double first = wall;
  const auto window_deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(c.warmup_seconds + c.seconds + 30.0));
  while ((s = NextReplayStats(stats, window_deadline, &wall)) && wall < first + c.warmup_seconds) {
  }
  if (!s) return Unavailable("bench-ingest: replay stats stopped during the warmup");
  const ReplayStats s0 = *s;
  const double t0 = wall;
  auto publishers_cpu = [&] {
    double sum = 0.0;
    for (const auto& p : publishers) sum += ProcessCpuSeconds(p->pid());
    return sum;
  };
  const double replay_cpu0 = ProcessCpuSeconds(replay.pid()), publishers_cpu0 = publishers_cpu();
  while ((s = NextReplayStats(stats, window_deadline, &wall)) && wall < t0 + c.seconds) {
  }
  if (!s) return Unavailable("bench-ingest: replay stats stopped during the measurement");
  const ReplayStats s1 = *s;
  const double replay_cpu = ProcessCpuSeconds(replay.pid()) - replay_cpu0;
  const double pub_cpu = publishers_cpu() - publishers_cpu0;
  const double dt = wall - t0;
  RunResult r;
  const double chunks =
      static_cast<double>(s1.inserts_total() - s0.inserts_total()) / c.chunk_steps;
  r.ingest_per_s = static_cast<double>(s1.inserts_total() - s0.inserts_total()) / dt;
  r.batches_per_s = static_cast<double>(s1.batches_served() - s0.batches_served()) / dt;
  r.replay_cpu_us_per_chunk = chunks > 0 ? replay_cpu * 1e6 / chunks : 0.0;
  r.publisher_cpu_us_per_chunk = chunks > 0 ? pub_cpu * 1e6 / chunks : 0.0;

  // Stop the clients, then check that the replay accounts for every published chunk.
  sampler.Signal(SIGTERM);
  for (auto& p : publishers) p->Signal(SIGTERM);
  uint64_t published = 0;
  for (int i = 0; i < c.publishers; ++i) {
    const int code = publishers[static_cast<size_t>(i)]->Wait(seconds(30));
    const std::string out = (dir / ("publisher" + std::to_string(i) + ".out")).string();
    const auto n = ReadCounter(out, "published_chunks");
    if (code != 0 || !n) {
      return Internal("bench-ingest: publisher " + std::to_string(i + 1) + " exited with " +
                      std::to_string(code) + " and no published_chunks line");
    }
    published += *n;
  }
  const int sampler_code = sampler.Wait(seconds(30));
  const uint64_t received =
      ReadCounter((dir / "sampler.out").string(), "batches_received").value_or(0);
  const uint64_t errors = ReadCounter((dir / "sampler.out").string(), "errors").value_or(0);
  const uint64_t expected = published * c.chunk_steps;
  const auto drain = Clock::now() + seconds(30);
  ReplayStats last = s1;
  while (last.inserts_total() + RejectedTotal(last) * c.chunk_steps < expected &&
         (s = NextReplayStats(stats, drain, &wall))) {
    last = *s;
  }
  replay.Signal(SIGTERM);
  const int replay_code = replay.Wait(seconds(30));
  spdlog::info(
      "bench-ingest run {}: {:.0f} transitions/s ({:.0f} chunks of {}/s) from {} "
      "publishers, {:.1f} batches of {}/s served; CPU per chunk: replay {:.1f} us "
      "({:.2f} cores), publishers {:.1f} us; published {} chunks, replay stored {} "
      "transitions, rejected {}; sampler got {} batches ({} errors)",
      run, r.ingest_per_s, r.ingest_per_s / c.chunk_steps, c.chunk_steps, c.publishers,
      r.batches_per_s, c.batch_size, r.replay_cpu_us_per_chunk, replay_cpu / dt,
      r.publisher_cpu_us_per_chunk, published, last.inserts_total(), RejectedTotal(last), received,
      errors);
  if (last.inserts_total() != expected || RejectedTotal(last) != 0) {
    return DataLoss("bench-ingest: publishers sent " + std::to_string(expected) +
                    " transitions, the replay accepted " + std::to_string(last.inserts_total()) +
                    " and rejected " + std::to_string(RejectedTotal(last)) + " chunks");
  }
  if (replay_code != 0 || sampler_code != 0) {
    return Internal("bench-ingest: col-replay serve exited with " + std::to_string(replay_code) +
                    ", the sampler with " + std::to_string(sampler_code));
  }
  return r;
}

}  // namespace

Result<IngestBenchResult> RunIngestBench(const IngestBenchConfig& c) {
  if (c.publishers <= 0 || c.chunk_steps == 0 || c.seconds <= 0 || c.runs <= 0 ||
      c.batch_size <= 0 || c.warmup_seconds < 0 || c.batches_per_s < 0) {
    return InvalidArgument(
        "bench-ingest: publishers, chunk, seconds, runs and batch size must be "
        "positive; warmup and batches-per-s >= 0");
  }
  // --dds-domain or $COL_DDS_DOMAIN, else a private one (not 0: the bench floods it).
  int domain = 100 + static_cast<int>(::getpid() % 100);
  if (c.dds.domain_id >= 0 || std::getenv("COL_DDS_DOMAIN") != nullptr) {
    COL_ASSIGN_OR_RETURN(domain, dds::ResolveDomainId(c.dds));
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("col_bench_ingest_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<double> ingest, batches, replay_cpu, publisher_cpu;
  Status failure;
  for (int run = 0; run < c.runs && failure.ok(); ++run) {
    auto r = RunOnce(c, domain, run, dir);
    if (!r.ok()) {
      failure = r.status();
      break;
    }
    ingest.push_back(r->ingest_per_s);
    batches.push_back(r->batches_per_s);
    replay_cpu.push_back(r->replay_cpu_us_per_chunk);
    publisher_cpu.push_back(r->publisher_cpu_us_per_chunk);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (!failure.ok()) return failure;
  IngestBenchResult out;
  out.ingest_per_s = Median(ingest);
  out.batches_per_s = Median(batches);
  out.chunks_per_s = out.ingest_per_s / c.chunk_steps;
  out.replay_cpu_us_per_chunk = Median(replay_cpu);
  out.publisher_cpu_us_per_chunk = Median(publisher_cpu);
  return out;
}

Status RunIngestPublisher(const IngestBenchConfig& c) {
  const std::atomic<bool>& stop = InstallStopSignals();
  dds::ParticipantConfig pc = c.dds;
  pc.name = "bench-ingest-publisher-" + std::to_string(c.actor_id);
  auto participant = dds::Participant::Create(pc);
  if (!participant.ok()) return participant.status();
  auto writer = dds::Writer<TransitionChunk>::Create(**participant, dds::kTransitions);
  if (!writer.ok()) return writer.status();
  if (Status st = writer->WaitForReaders(1, milliseconds(30000)); !st.ok()) {
    return st.WithContext("publisher " + std::to_string(c.actor_id) +
                          ": no col-replay on col/transitions");
  }
  // A pool of valid chunks; each write stamps a fresh identity on one of them,
  // as col-actor's adder does: episodes of ~1000 steps cut into chunks.
  const EnvSpec env = LanderSpec();
  std::vector<TransitionChunk> pool;
  for (uint64_t i = 0; i < 16; ++i) {
    pool.push_back(SyntheticChunk(env, c.chunk_steps, 1000003 * c.actor_id + i, c.actor_id));
  }
  std::random_device rd;
  const uint64_t incarnation = (static_cast<uint64_t>(rd()) << 32) ^ rd() ^ 1;
  const uint64_t chunks_per_episode = std::max<uint64_t>(1, 1000 / c.chunk_steps);
  uint64_t published = 0;
  while (!stop.load()) {
    // A writer whose reader was dropped (a lease missed on a starved machine) would
    // write into the void at full speed: only write while the replay is matched.
    if (writer->matched_readers() == 0) {
      std::this_thread::sleep_for(milliseconds(10));
      continue;
    }
    TransitionChunk& chunk = pool[published % pool.size()];
    chunk.set_incarnation(incarnation);
    chunk.set_sequence(published);
    chunk.set_episode_id(published / chunks_per_episode);
    chunk.set_first_step(static_cast<uint32_t>((published % chunks_per_episode) * c.chunk_steps));
    chunk.set_policy_version(published / 100);
    Status st = writer->Write(chunk);
    if (st.code() == StatusCode::kDeadlineExceeded) continue;  // held back: retry the same chunk
    if (!st.ok()) return st.WithContext("publisher " + std::to_string(c.actor_id));
    ++published;
  }
  if (Status st = writer->WaitForAcknowledgments(milliseconds(20000)); !st.ok()) {
    spdlog::warn("publisher {}: not every chunk acknowledged: {}", c.actor_id, st.ToString());
  }
  std::printf("published_chunks=%llu\n", static_cast<unsigned long long>(published));
  std::fflush(stdout);
  return Status::Ok();
}

Status RunIngestSampler(const IngestBenchConfig& c) {
  const std::atomic<bool>& stop = InstallStopSignals();
  dds::ParticipantConfig pc = c.dds;
  pc.name = "bench-ingest-sampler";
  auto participant = dds::Participant::Create(pc);
  if (!participant.ok()) return participant.status();
  auto demos = dds::Writer<Demonstration>::Create(**participant, dds::kDemonstrations);
  auto requests = dds::Writer<SampleRequest>::Create(**participant, dds::kSampleRequests);
  auto batches = dds::Reader<SampleBatch>::Create(**participant, dds::kSampleBatches);
  if (!demos.ok() || !requests.ok() || !batches.ok()) {
    return Unavailable("sampler: DDS endpoints not created");
  }
  if (!demos->WaitForReaders(1, milliseconds(30000)).ok() ||
      !requests->WaitForReaders(1, milliseconds(30000)).ok() ||
      !batches->WaitForWriters(1, milliseconds(30000)).ok()) {
    return DeadlineExceeded("sampler: col-replay not matched within 30 s");
  }
  // The expert buffer, so fixed-ratio batches can be made.
  Demonstration demo;
  *demo.mutable_env() = LanderSpec();
  demo.set_source("bench-ingest");
  *demo.mutable_episode() = SyntheticEpisode(LanderSpec(), 1000, 7);
  if (Status st = demos->Write(demo); !st.ok()) {
    return st.WithContext("sampler: demonstration not sent");
  }
  uint64_t received = 0, errors = 0, id = 0;
  const auto period = c.batches_per_s > 0
                          ? std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(1.0 / c.batches_per_s))
                          : Clock::duration::zero();
  auto next = Clock::now();
  while (!stop.load()) {
    SampleRequest request;
    request.set_learner_id(7);
    request.set_request_id(++id);
    request.set_batch_size(static_cast<uint32_t>(c.batch_size));
    request.set_timeout_ms(5000);
    if (Status st = requests->Write(request); !st.ok()) {
      spdlog::warn("sampler: request not sent: {}", st.ToString());
      continue;
    }
    bool answered = false;
    const auto deadline = Clock::now() + seconds(10);
    while (!answered && !stop.load() && Clock::now() < deadline) {
      auto got = batches->WaitTake(milliseconds(100));
      if (!got.ok()) return got.status().WithContext("sampler");
      for (const SampleBatch& b : *got) {
        if (b.request_id() != id) continue;
        answered = true;
        // Parsed as a learner would (the cost of using the batch is part of the load).
        if (!b.error().empty() || !BatchFromProto(b).ok()) {
          ++errors;
        } else {
          ++received;
        }
      }
    }
    if (period > Clock::duration::zero()) {
      next += period;
      const auto now = Clock::now();
      if (next > now) {
        std::this_thread::sleep_until(next);
      } else {
        next = now;
      }
    }
  }
  std::printf("batches_received=%llu errors=%llu\n", static_cast<unsigned long long>(received),
              static_cast<unsigned long long>(errors));
  std::fflush(stdout);
  return Status::Ok();
}

}  // namespace col::replay
