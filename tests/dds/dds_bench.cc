// col-dds-bench: the DDS transport between two processes, measured. The driver
// (this process) spawns itself as the receiving peer and, per profile and run:
//   1. writes --chunks 64-step LunarLander TransitionChunks on col/transitions
//      as fast as reliable KEEP_ALL allows; the peer reports messages/s and MB/s
//      between its first and last sample;
//   2. writes --snapshots ~150 KB WeightSnapshots on col/weights, one every
//      --snapshot-gap-ms; the peer reports publish-to-receive latency p50/p99
//      (steady_clock is shared by processes on one Linux host);
//   3. ping-pongs --pings small messages (SampleRequest -> SampleBatch echo),
//      reporting round-trip p50/p99.
// Prints one line per run and the medians. Not a test: nothing is asserted.
#include <limits.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "idl/base/log.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/wire.h"
#include "idl/dds/writer.h"
#include "idl/proto/replay.pb.h"
#include "idl/proto/transitions.pb.h"
#include "idl/proto/weights.pb.h"
#include "tests/dds/peer_process.h"
#include "tests/dds/test_messages.h"

namespace col::dds::testing {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct BenchConfig {
  std::vector<std::string> profiles = {"local", "local-udp"};  // participant profiles to compare
  int runs = 3;                        // repetitions per profile (medians are reported)
  uint64_t chunks = 30000;             // chunks in the throughput phase
  uint64_t snapshots = 200;            // weight snapshots in the latency phase
  size_t snapshot_bytes = 150 * 1024;  // size of one snapshot's float data
  int snapshot_gap_ms = 5;             // pause between snapshots (KEEP_LAST 1 would drop otherwise)
  uint64_t pings = 2000;               // round trips of the small-message phase
  // Internal: run as the peer with this profile and domain.
  std::string peer_profile;
  int domain = -1;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

double Median(std::vector<double> v) { return Percentile(std::move(v), 0.5); }

double NowUs() {
  return std::chrono::duration<double, std::micro>(Clock::now().time_since_epoch()).count();
}

Status Fail(const std::string& what) { return Internal(what); }

// CPU seconds (user + system, all threads) this process has used.
double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// ---- peer --------------------------------------------------------------------

Status RunPeer(const BenchConfig& c) {
  ParticipantConfig pc;
  pc.profile = c.peer_profile;
  pc.domain_id = c.domain;
  pc.name = "col-dds-bench/peer";
  COL_ASSIGN_OR_RETURN(auto participant, Participant::Create(pc));
  COL_ASSIGN_OR_RETURN(auto chunks, Reader<TransitionChunk>::Create(*participant, kTransitions));
  COL_ASSIGN_OR_RETURN(auto weights, Reader<WeightSnapshot>::Create(*participant, kWeights));
  COL_ASSIGN_OR_RETURN(auto requests, Reader<SampleRequest>::Create(*participant, kSampleRequests));
  COL_ASSIGN_OR_RETURN(auto replies, Writer<SampleBatch>::Create(*participant, kSampleBatches));
  std::printf("ready\n");
  std::fflush(stdout);

  // 1. Throughput.
  uint64_t got = 0;
  uint64_t bytes = 0;
  Clock::time_point first;
  Clock::time_point last;
  double cpu_first = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(120);
  while (got < c.chunks && Clock::now() < deadline) {
    COL_ASSIGN_OR_RETURN(auto batch, chunks.WaitTake(milliseconds(100), 1024));
    if (batch.empty()) continue;
    const auto now = Clock::now();
    if (got == 0) {
      first = now;
      cpu_first = CpuSeconds();
    }
    last = now;
    for (const auto& m : batch) bytes += EncodedSize(m);
    got += batch.size();
  }
  const double secs = std::chrono::duration<double>(last - first).count();
  const double cpu = CpuSeconds() - cpu_first;
  std::printf("chunks %llu bytes %llu seconds %.6f cpu %.6f\n",
              static_cast<unsigned long long>(got), static_cast<unsigned long long>(bytes), secs,
              cpu);
  std::fflush(stdout);

  // 2. Weight snapshot latency.
  std::vector<double> latency_us;
  const auto wdeadline = Clock::now() + std::chrono::seconds(60);
  while (latency_us.size() < c.snapshots && Clock::now() < wdeadline) {
    COL_ASSIGN_OR_RETURN(auto batch, weights.WaitTake(milliseconds(500)));
    if (batch.empty() && latency_us.size() > 0) break;  // the driver is done
    const double now = NowUs();
    for (const auto& w : batch) latency_us.push_back(now - w.publish_time() * 1e6);
  }
  std::printf("snapshots %zu p50_us %.1f p99_us %.1f\n", latency_us.size(),
              Percentile(latency_us, 0.5), Percentile(latency_us, 0.99));
  std::fflush(stdout);

  // 3. Echo small messages until the driver closes our stdin... or pings done.
  uint64_t echoed = 0;
  const auto pdeadline = Clock::now() + std::chrono::seconds(60);
  SampleBatch reply;
  while (echoed < c.pings && Clock::now() < pdeadline) {
    COL_ASSIGN_OR_RETURN(auto batch, requests.WaitTake(milliseconds(500)));
    for (const auto& r : batch) {
      reply.set_learner_id(r.learner_id());
      reply.set_request_id(r.request_id());
      COL_RETURN_IF_ERROR(replies.Write(reply));
      ++echoed;
    }
  }
  COL_RETURN_IF_ERROR(replies.WaitForAcknowledgments(milliseconds(5000)));
  std::printf("echoed %llu\n", static_cast<unsigned long long>(echoed));
  std::fflush(stdout);
  std::string line;
  while (std::getline(std::cin, line)) {
  }
  return Status::Ok();
}

// ---- driver ------------------------------------------------------------------

struct RunResult {
  double chunks_per_s = 0;
  double chunk_mb_per_s = 0;
  double writer_cpu_us_per_chunk = 0;  // CPU of the writing process per chunk
  double reader_cpu_us_per_chunk = 0;  // CPU of the reading process per chunk
  uint64_t chunk_timeout_retries = 0;
  double snapshot_p50_us = 0;
  double snapshot_p99_us = 0;
  size_t snapshots_received = 0;
  double rtt_p50_us = 0;
  double rtt_p99_us = 0;
};

std::map<std::string, double> ParseLine(const std::string& line) {
  std::map<std::string, double> out;
  std::istringstream in(line);
  std::string key;
  double value;
  while (in >> key >> value) out[key] = value;
  return out;
}

Result<RunResult> RunOnce(const BenchConfig& c, const std::string& profile, const char* self) {
  const int domain = LeaseDomainId();
  auto peer =
      PeerProcess::Start({self, "--peer-profile", profile, "--domain", std::to_string(domain),
                          "--chunks", std::to_string(c.chunks), "--snapshots",
                          std::to_string(c.snapshots), "--pings", std::to_string(c.pings)});
  if (!peer) return Fail("could not start the peer");
  ParticipantConfig pc;
  pc.profile = profile;
  pc.domain_id = domain;
  pc.name = "col-dds-bench/driver";
  COL_ASSIGN_OR_RETURN(auto participant, Participant::Create(pc));
  COL_ASSIGN_OR_RETURN(auto chunks, Writer<TransitionChunk>::Create(*participant, kTransitions));
  COL_ASSIGN_OR_RETURN(auto weights, Writer<WeightSnapshot>::Create(*participant, kWeights));
  COL_ASSIGN_OR_RETURN(auto requests, Writer<SampleRequest>::Create(*participant, kSampleRequests));
  COL_ASSIGN_OR_RETURN(auto replies, Reader<SampleBatch>::Create(*participant, kSampleBatches));
  const milliseconds kWait(30000);
  auto line = peer->ReadLine(kWait);
  if (!line || *line != "ready") return Fail("peer did not start");
  COL_RETURN_IF_ERROR(chunks.WaitForReaders(1, kWait));
  COL_RETURN_IF_ERROR(weights.WaitForReaders(1, kWait));
  COL_RETURN_IF_ERROR(requests.WaitForReaders(1, kWait));
  COL_RETURN_IF_ERROR(replies.WaitForWriters(1, kWait));

  RunResult r;
  // 1. Throughput: prebuilt chunks, so the loop measures the transport.
  std::vector<TransitionChunk> prebuilt;
  for (uint64_t i = 0; i < 64; ++i) prebuilt.push_back(MakeChunk(1, i));
  const double cpu_start = CpuSeconds();
  for (uint64_t i = 0; i < c.chunks; ++i) {
    TransitionChunk& m = prebuilt[i % prebuilt.size()];
    m.set_sequence(i);
    COL_RETURN_IF_ERROR(chunks.Write(m));
  }
  COL_RETURN_IF_ERROR(chunks.WaitForAcknowledgments(milliseconds(60000)));
  r.writer_cpu_us_per_chunk = (CpuSeconds() - cpu_start) * 1e6 / static_cast<double>(c.chunks);
  line = peer->ReadLine(milliseconds(150000));
  if (!line) return Fail("peer did not report the throughput phase");
  auto t = ParseLine(*line);
  if (t["chunks"] != static_cast<double>(c.chunks)) return Fail("peer lost chunks: " + *line);
  r.chunks_per_s = (t["chunks"] - 1) / t["seconds"];
  r.chunk_mb_per_s = t["bytes"] / t["seconds"] / 1e6;
  r.chunk_timeout_retries = chunks.timeout_retries();
  r.reader_cpu_us_per_chunk = t["cpu"] * 1e6 / t["chunks"];

  // 2. Snapshot latency.
  WeightSnapshot w = MakeWeights(c.snapshot_bytes, 1);
  for (uint64_t i = 0; i < c.snapshots; ++i) {
    w.set_version(i + 1);
    w.set_publish_time(NowUs() * 1e-6);
    COL_RETURN_IF_ERROR(weights.Write(w));
    std::this_thread::sleep_for(milliseconds(c.snapshot_gap_ms));
  }
  line = peer->ReadLine(milliseconds(90000));
  if (!line) return Fail("peer did not report the snapshot phase");
  t = ParseLine(*line);
  r.snapshots_received = static_cast<size_t>(t["snapshots"]);
  r.snapshot_p50_us = t["p50_us"];
  r.snapshot_p99_us = t["p99_us"];

  // 3. Round trips.
  std::vector<double> rtt_us;
  SampleRequest req;
  req.set_learner_id(1);
  req.set_batch_size(256);
  for (uint64_t i = 0; i < c.pings; ++i) {
    req.set_request_id(i);
    const auto start = Clock::now();
    COL_RETURN_IF_ERROR(requests.Write(req));
    bool answered = false;
    while (!answered) {
      COL_ASSIGN_OR_RETURN(auto got, replies.WaitTake(milliseconds(5000)));
      if (got.empty()) return Fail("no echo for ping " + std::to_string(i));
      for (const auto& b : got) answered |= b.request_id() == i;
    }
    rtt_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
  }
  r.rtt_p50_us = Percentile(rtt_us, 0.5);
  r.rtt_p99_us = Percentile(rtt_us, 0.99);
  line = peer->ReadLine(milliseconds(30000));
  peer->CloseStdin();
  if (peer->Wait(milliseconds(30000)) != 0) return Fail("peer failed");
  return r;
}

int Main(int argc, char** argv) {
  BenchConfig c;
  CLI::App app("col DDS transport benchmark (two processes)");
  app.add_option("--profiles", c.profiles, "participant profiles to compare");
  app.add_option("--runs", c.runs, "runs per profile");
  app.add_option("--chunks", c.chunks, "chunks in the throughput phase");
  app.add_option("--snapshots", c.snapshots, "weight snapshots in the latency phase");
  app.add_option("--snapshot-bytes", c.snapshot_bytes, "float bytes per snapshot");
  app.add_option("--snapshot-gap-ms", c.snapshot_gap_ms, "pause between snapshots");
  app.add_option("--pings", c.pings, "small-message round trips");
  app.add_option("--peer-profile", c.peer_profile, "internal: run as the peer")->group("");
  app.add_option("--domain", c.domain, "internal: peer's domain")->group("");
  CLI11_PARSE(app, argc, argv);
  if (Status s = SetupLogging("col-dds-bench", "warn"); !s.ok()) return 2;

  if (!c.peer_profile.empty()) {
    Status s = RunPeer(c);
    if (!s.ok()) std::fprintf(stderr, "col-dds-bench peer: %s\n", s.ToString().c_str());
    return s.ok() ? 0 : 1;
  }
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) return 1;
  self[n] = '\0';

  const size_t chunk_bytes = EncodedSize(MakeChunk(1, 0));
  std::printf("chunk: 64 steps, obs 8, action 2, %zu bytes on the wire; snapshot %zu bytes\n",
              chunk_bytes, EncodedSize(MakeWeights(c.snapshot_bytes, 1)));
  int failures = 0;
  for (const std::string& profile : c.profiles) {
    std::vector<double> tput, mbs, wcpu, rcpu, p50, p99, rtt50, rtt99;
    for (int run = 0; run < c.runs; ++run) {
      auto r = RunOnce(c, profile, self);
      CleanSharedMemory();
      if (!r.ok()) {
        std::printf("%-9s run %d FAILED: %s\n", profile.c_str(), run,
                    r.status().ToString().c_str());
        ++failures;
        continue;
      }
      std::printf(
          "%-9s run %d: %8.0f chunks/s %7.1f MB/s (cpu/chunk writer %.1f us reader %.1f us, "
          "retries %llu) | snapshot p50 %7.1f us p99 %8.1f us (%zu/%llu) | rtt p50 %6.1f us "
          "p99 %7.1f us\n",
          profile.c_str(), run, r->chunks_per_s, r->chunk_mb_per_s, r->writer_cpu_us_per_chunk,
          r->reader_cpu_us_per_chunk, static_cast<unsigned long long>(r->chunk_timeout_retries),
          r->snapshot_p50_us, r->snapshot_p99_us, r->snapshots_received,
          static_cast<unsigned long long>(c.snapshots), r->rtt_p50_us, r->rtt_p99_us);
      std::fflush(stdout);
      tput.push_back(r->chunks_per_s);
      mbs.push_back(r->chunk_mb_per_s);
      wcpu.push_back(r->writer_cpu_us_per_chunk);
      rcpu.push_back(r->reader_cpu_us_per_chunk);
      p50.push_back(r->snapshot_p50_us);
      p99.push_back(r->snapshot_p99_us);
      rtt50.push_back(r->rtt_p50_us);
      rtt99.push_back(r->rtt_p99_us);
    }
    std::printf(
        "%-9s MEDIAN of %zu: %8.0f chunks/s %7.1f MB/s (cpu/chunk writer %.1f us reader "
        "%.1f us) | snapshot p50 %7.1f us p99 %8.1f us | rtt p50 %6.1f us p99 %7.1f us\n",
        profile.c_str(), tput.size(), Median(tput), Median(mbs), Median(wcpu), Median(rcpu),
        Median(p50), Median(p99), Median(rtt50), Median(rtt99));
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace col::dds::testing

int main(int argc, char** argv) { return col::dds::testing::Main(argc, argv); }
