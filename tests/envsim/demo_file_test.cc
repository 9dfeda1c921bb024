// Demonstration files round-trip, and every kind of bad file is rejected with an
// error naming the file, episode and field; a truncated file loads what is whole,
// a damaged one (a checksum that does not match) nothing; v1 files still load.
#include "envsim/demo_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "idl/checkpoint_file.h"

namespace col::envsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A tiny deterministic environment: obs = (t, seed % 7, 1), terminates after
// 3 + seed % 5 steps, or is truncated at max_episode_steps.
class CountingEnv final : public Environment {
 public:
  explicit CountingEnv(int max_steps = 10) {
    spec_.name = "counting";
    spec_.obs_dim = 3;
    spec_.action_dim = 2;
    spec_.action_low = {-1.0f, -1.0f};
    spec_.action_high = {1.0f, 1.0f};
    spec_.max_episode_steps = max_steps;
  }
  const EnvironmentSpec& spec() const override { return spec_; }
  void Reset(uint64_t seed, std::span<float> obs) override {
    seed_ = seed;
    t_ = 0;
    Write(obs);
  }
  StepResult Step(std::span<const float> action, std::span<float> obs) override {
    last_action_[0] = action[0];
    last_action_[1] = action[1];
    ++t_;
    Write(obs);
    StepResult r;
    r.reward = 0.5f * static_cast<float>(t_);
    if (t_ >= 3 + static_cast<int>(seed_ % 5)) {
      r.terminated = true;
      r.end = END_LANDED;
    } else if (t_ >= spec_.max_episode_steps) {
      r.truncated = true;
      r.end = END_TIME_LIMIT;
    }
    return r;
  }
  float last_action_[2] = {0, 0};

 private:
  void Write(std::span<float> obs) const {
    obs[0] = static_cast<float>(t_);
    obs[1] = static_cast<float>(seed_ % 7);
    obs[2] = 1.0f;
  }
  EnvironmentSpec spec_;
  uint64_t seed_ = 0;
  int t_ = 0;
};

// Pushes out of bounds on the first component so the recording's clipping shows.
class FixedExpert final : public Expert {
 public:
  void Reset(uint64_t seed) override { reset_seed_ = seed; }
  void Act(std::span<const float> obs, std::span<float> action) override {
    action[0] = 3.0f;
    action[1] = 0.1f * obs[0];
  }
  uint64_t reset_seed_ = 12345;
};

class DemoFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("col_demo_file_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  DemoFileHeader Header() const {
    DemoFileHeader h;
    *h.mutable_env() = env_.spec().ToProto();
    h.set_source(DEMO_SOURCE_SCRIPTED);
    h.set_expert("fixed");
    h.set_note("test");
    return h;
  }

  std::vector<DemoEpisode> Record(int n) {
    std::vector<DemoEpisode> out;
    FixedExpert expert;
    for (int i = 0; i < n; ++i) {
      Result<DemoEpisode> e = RecordEpisode(env_, expert, static_cast<uint64_t>(i));
      EXPECT_TRUE(e.ok()) << e.status().ToString();
      out.push_back(*e);
    }
    return out;
  }

  fs::path dir_;
  CountingEnv env_;
};

TEST_F(DemoFileTest, RecordEpisodeFillsEveryField) {
  FixedExpert expert;
  Result<DemoEpisode> e = RecordEpisode(env_, expert, 2);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_EQ(expert.reset_seed_, 2u);
  EXPECT_EQ(e->seed(), 2u);
  ASSERT_EQ(e->num_steps(), 5u);  // 3 + 2 % 5
  EXPECT_EQ(e->obs_size(), 15);
  EXPECT_EQ(e->next_obs_size(), 15);
  EXPECT_EQ(e->action_size(), 10);
  EXPECT_FLOAT_EQ(e->action(0), 1.0f);  // 3.0 clipped to the bound
  EXPECT_FLOAT_EQ(e->action(3), 0.1f);  // second step, obs[0] = 1
  EXPECT_FLOAT_EQ(e->obs(3), 1.0f);     // obs of step 1 = next_obs of step 0
  EXPECT_FLOAT_EQ(e->next_obs(0), 1.0f);
  EXPECT_TRUE(e->terminal(4));
  EXPECT_FALSE(e->terminal(3));
  EXPECT_FALSE(e->truncated(4));
  EXPECT_EQ(e->end(), END_LANDED);
  EXPECT_DOUBLE_EQ(e->episode_return(), 0.5 * (1 + 2 + 3 + 4 + 5));
}

TEST_F(DemoFileTest, RecordEpisodeMarksTruncation) {
  CountingEnv short_env(/*max_steps=*/4);
  FixedExpert expert;
  Result<DemoEpisode> e = RecordEpisode(short_env, expert, 4);  // would end at 7
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  ASSERT_EQ(e->num_steps(), 4u);
  EXPECT_TRUE(e->truncated(3));
  EXPECT_FALSE(e->terminal(3));
  EXPECT_EQ(e->end(), END_TIME_LIMIT);
}

TEST_F(DemoFileTest, RoundTrip) {
  const std::vector<DemoEpisode> episodes = Record(5);
  DemoFileHeader header = Header();
  for (const DemoEpisode& e : episodes) header.add_seeds(e.seed());
  const std::string path = Path("demos.pb");
  ASSERT_TRUE(WriteDemoFile(path, header, episodes).ok());
  EXPECT_FALSE(fs::exists(path + ".tmp." + std::to_string(::getpid())));

  Result<DemoFile> f = ReadDemoFile(path, &env_.spec());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_FALSE(f->truncated);
  EXPECT_TRUE(f->warning.empty());
  EXPECT_EQ(f->header.format(), kDemoFormat);
  EXPECT_EQ(f->header.num_episodes(), 5u);
  EXPECT_EQ(f->header.expert(), "fixed");
  EXPECT_EQ(f->header.seeds_size(), 5);
  ASSERT_EQ(f->episodes.size(), episodes.size());
  for (size_t i = 0; i < episodes.size(); ++i) {
    EXPECT_EQ(f->episodes[i].SerializeAsString(), episodes[i].SerializeAsString()) << i;
  }
}

TEST_F(DemoFileTest, ZeroEpisodesRoundTrip) {
  const std::string path = Path("empty_set.pb");
  ASSERT_TRUE(WriteDemoFile(path, Header(), {}).ok());
  Result<DemoFile> f = ReadDemoFile(path);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_TRUE(f->episodes.empty());
  EXPECT_FALSE(f->truncated);
}

TEST_F(DemoFileTest, OverwritesAnExistingFile) {
  const std::string path = Path("demos.pb");
  ASSERT_TRUE(WriteDemoFile(path, Header(), Record(3)).ok());
  ASSERT_TRUE(WriteDemoFile(path, Header(), Record(1)).ok());
  Result<DemoFile> f = ReadDemoFile(path);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->episodes.size(), 1u);
}

// The framings a file can be written in by hand.
enum class Framing {
  kChecksummed,  // col.demos.v2: every record followed by its FNV-1a 64
  kV1,           // col.demos.v1: records only
};

// Writes a file by hand (bypassing WriteDemoFile's validation), in `framing`;
// header.format() is written as given.
void WriteRaw(const std::string& path, const DemoFileHeader& header,
              const std::vector<DemoEpisode>& episodes, Framing framing = Framing::kChecksummed) {
  std::string bytes;
  auto put = [&bytes, framing](const google::protobuf::Message& m) {
    std::string record;
    const std::string body = m.SerializeAsString();
    uint32_t n = static_cast<uint32_t>(body.size());
    while (n >= 0x80) {
      record.push_back(static_cast<char>((n & 0x7f) | 0x80));
      n >>= 7;
    }
    record.push_back(static_cast<char>(n));
    record += body;
    bytes += record;
    if (framing == Framing::kChecksummed) {
      const uint64_t sum = Fnv1a64(record);
      for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<char>(sum >> (8 * i)));
    }
  };
  put(header);
  for (const DemoEpisode& e : episodes) put(e);
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Where each record (size prefix and message) of a v2 file starts and ends.
struct Span {
  size_t begin, end;
};
std::vector<Span> RecordSpans(const std::string& bytes) {
  std::vector<Span> spans;
  for (size_t at = 0; at < bytes.size();) {
    uint64_t size = 0;
    size_t p = at;
    for (int shift = 0;; shift += 7) {
      const auto b = static_cast<unsigned char>(bytes.at(p++));
      size |= static_cast<uint64_t>(b & 0x7f) << shift;
      if ((b & 0x80) == 0) break;
    }
    spans.push_back({at, p + size});
    at = p + size + 8;
  }
  return spans;
}

TEST_F(DemoFileTest, WritesVersion2WithAChecksumAfterEveryRecord) {
  const std::vector<DemoEpisode> episodes = Record(3);
  const std::string path = Path("demos.pb");
  ASSERT_TRUE(WriteDemoFile(path, Header(), episodes).ok());
  const std::string bytes = ReadBytes(path);
  const std::vector<Span> spans = RecordSpans(bytes);
  ASSERT_EQ(spans.size(), 4u);  // the header and 3 episodes
  EXPECT_EQ(spans.back().end + 8, bytes.size());
  for (const Span& s : spans) {
    const uint64_t sum = Fnv1a64(std::string_view(bytes).substr(s.begin, s.end - s.begin));
    uint64_t stored = 0;
    for (int i = 0; i < 8; ++i) {
      stored |= static_cast<uint64_t>(static_cast<unsigned char>(bytes[s.end + i])) << (8 * i);
    }
    EXPECT_EQ(stored, sum) << "record at " << s.begin;
  }
  // The same bytes as the hand-written v2 framing.
  DemoFileHeader header = Header();
  header.set_format(kDemoFormat);
  header.set_num_episodes(3);
  WriteRaw(Path("raw.pb"), header, episodes);
  EXPECT_EQ(ReadBytes(Path("raw.pb")), bytes);
}

// Issue 14: 4 zeroed bytes in the middle of a record used to load silently.
TEST_F(DemoFileTest, ZeroedBytesInsideAnEpisodeAreDataLossNamingFileAndEpisode) {
  const std::string path = Path("demos.pb");
  ASSERT_TRUE(WriteDemoFile(path, Header(), Record(5)).ok());
  const std::string original = ReadBytes(path);
  const std::vector<Span> spans = RecordSpans(original);
  ASSERT_EQ(spans.size(), 6u);  // the header and 5 episodes

  // Episode 2 of 5, and the last one: damage is an error wherever it is, never
  // a shorter file (no episode comes back).
  for (const int episode : {2, 4}) {
    const Span s = spans[1 + episode];
    const size_t mid = (s.begin + s.end) / 2;
    ASSERT_GT(mid, s.begin + 4);
    std::string bytes = original;
    bytes.replace(mid, 4, std::string(4, '\0'));
    ASSERT_NE(bytes, original);
    WriteBytes(path, bytes);
    Result<DemoFile> f = ReadDemoFile(path, &env_.spec());
    ASSERT_FALSE(f.ok()) << "episode " << episode << ": loaded " << f->episodes.size();
    EXPECT_EQ(f.status().code(), StatusCode::kDataLoss);
    EXPECT_THAT(f.status().message(), HasSubstr(path + ": episode " + std::to_string(episode) +
                                                ": checksum does not match"));
  }

  // A damaged checksum is damage too.
  std::string bytes = original;
  bytes[spans[2].end] = static_cast<char>(bytes[spans[2].end] ^ 0x01);
  WriteBytes(path, bytes);
  Result<DemoFile> f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_THAT(f.status().message(), HasSubstr(path + ": episode 1: checksum does not match"));
}

TEST_F(DemoFileTest, AFlippedByteInTheHeaderIsDataLossNamingTheHeader) {
  const std::string path = Path("demos.pb");
  ASSERT_TRUE(WriteDemoFile(path, Header(), Record(2)).ok());
  std::string bytes = ReadBytes(path);
  // A byte of the note "test": the header still parses, with other contents.
  const size_t at = bytes.find("test");
  ASSERT_NE(at, std::string::npos);
  ASSERT_LT(at, RecordSpans(bytes)[0].end);
  bytes[at] = 'b';
  WriteBytes(path, bytes);
  Result<DemoFile> f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(f.status().message(), HasSubstr(path + ": header: checksum does not match"));
}

TEST_F(DemoFileTest, Version1FilesWithoutChecksumsStillLoadWithAWarning) {
  const std::vector<DemoEpisode> episodes = Record(3);
  DemoFileHeader header = Header();
  header.set_format(kDemoFormatV1);
  header.set_num_episodes(3);
  const std::string path = Path("old.pb");
  WriteRaw(path, header, episodes, Framing::kV1);
  Result<DemoFile> f = ReadDemoFile(path, &env_.spec());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_FALSE(f->truncated);
  EXPECT_EQ(f->header.format(), kDemoFormatV1);
  ASSERT_EQ(f->episodes.size(), 3u);
  for (size_t i = 0; i < episodes.size(); ++i) {
    EXPECT_EQ(f->episodes[i].SerializeAsString(), episodes[i].SerializeAsString()) << i;
  }
  EXPECT_THAT(f->warning, HasSubstr(path + ": format col.demos.v1"));
  EXPECT_THAT(f->warning, HasSubstr("no checksum"));

  // Cut short, a v1 file still loads its complete episodes, with both warnings.
  WriteRaw(path, header, episodes, Framing::kV1);
  fs::resize_file(path, fs::file_size(path) - 10);
  f = ReadDemoFile(path);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_TRUE(f->truncated);
  EXPECT_EQ(f->episodes.size(), 2u);
  EXPECT_THAT(f->warning, HasSubstr("2 complete"));
  EXPECT_THAT(f->warning, HasSubstr("no checksum"));

  // A v2 header without checksums: the header's is missing.
  header.set_format(kDemoFormat);
  WriteRaw(path, header, episodes, Framing::kV1);
  f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_THAT(f.status().message(), HasSubstr(path + ": header: checksum does not match"));
}

TEST_F(DemoFileTest, WrongFormatStringIsRejected) {
  DemoFileHeader header = Header();
  header.set_format("col.demos.v0");
  header.set_num_episodes(1);
  const std::string path = Path("old.pb");
  WriteRaw(path, header, Record(1));
  Result<DemoFile> f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(f.status().message(), HasSubstr(path));
  EXPECT_THAT(f.status().message(), HasSubstr("col.demos.v0"));
}

TEST_F(DemoFileTest, NotAProtobufIsRejected) {
  const std::string path = Path("text.pb");
  std::ofstream(path) << "\x05hello this is not a demonstration file at all";
  Result<DemoFile> f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(f.status().message(), HasSubstr(path));
}

TEST_F(DemoFileTest, EnvMismatchIsRejected) {
  const std::string path = Path("demos.pb");
  ASSERT_TRUE(WriteDemoFile(path, Header(), Record(2)).ok());
  EnvironmentSpec other = env_.spec();
  other.obs_dim = 8;
  Result<DemoFile> f = ReadDemoFile(path, &other);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(f.status().message(), HasSubstr(path));
  EXPECT_THAT(f.status().message(), HasSubstr("obs dim 3"));

  other = env_.spec();
  other.name = "lunar-lander-continuous";
  f = ReadDemoFile(path, &other);
  ASSERT_FALSE(f.ok());
  EXPECT_THAT(f.status().message(), HasSubstr("counting"));
}

TEST_F(DemoFileTest, WrongDimensionNamesEpisodeAndField) {
  std::vector<DemoEpisode> episodes = Record(4);
  episodes[3].mutable_next_obs()->RemoveLast();
  DemoFileHeader header = Header();
  header.set_format(kDemoFormat);
  header.set_num_episodes(4);
  const std::string path = Path("demos.pb");
  WriteRaw(path, header, episodes);
  Result<DemoFile> f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kInvalidArgument);
  // Episode 3 has 3 + 3 % 5 = 6 steps.
  EXPECT_THAT(f.status().message(),
              HasSubstr(path + ": episode 3: next_obs has 17 values, expected 18 (6 steps x "
                               "obs_dim 3)"));
}

TEST_F(DemoFileTest, WriterRefusesInvalidEpisodes) {
  std::vector<DemoEpisode> episodes = Record(2);
  episodes[1].mutable_reward()->Add(1.0f);
  const std::string path = Path("demos.pb");
  const Status s = WriteDemoFile(path, Header(), episodes);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("episode 1: reward has"));
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(DemoFileTest, NonFiniteValuesAreRejectedNamingTheEpisode) {
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    std::vector<DemoEpisode> episodes = Record(3);
    episodes[2].mutable_action()->Set(5, bad);  // step 2, component 1
    DemoFileHeader header = Header();
    header.set_format(kDemoFormat);
    header.set_num_episodes(3);
    const std::string path = Path("bad.pb");
    WriteRaw(path, header, episodes);
    Result<DemoFile> f = ReadDemoFile(path);
    ASSERT_FALSE(f.ok());
    EXPECT_THAT(f.status().message(), HasSubstr("episode 2: action[5]"));
    EXPECT_THAT(f.status().message(), HasSubstr("step 2"));
    EXPECT_THAT(f.status().message(), HasSubstr("finite"));
  }
}

TEST_F(DemoFileTest, EndFlagBeforeLastStepIsRejected) {
  std::vector<DemoEpisode> episodes = Record(1);
  episodes[0].set_terminal(1, true);
  DemoFileHeader header = Header();
  header.set_format(kDemoFormat);
  header.set_num_episodes(1);
  const std::string path = Path("flags.pb");
  WriteRaw(path, header, episodes);
  Result<DemoFile> f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_THAT(f.status().message(), HasSubstr("episode 0: terminal[1] is set before the last"));
}

TEST_F(DemoFileTest, TruncatedFileLoadsTheCompleteEpisodes) {
  const std::string full = Path("full.pb");
  ASSERT_TRUE(WriteDemoFile(full, Header(), Record(5)).ok());
  // Find where episode 3 starts by writing the first 3 alone.
  const std::string three = Path("three.pb");
  std::vector<DemoEpisode> first = Record(5);
  first.resize(3);
  DemoFileHeader header = Header();
  ASSERT_TRUE(WriteDemoFile(three, header, first).ok());
  // Same header except num_episodes, which is a varint of equal length (3 vs 5).
  const auto cut = fs::file_size(three) + 10;  // 10 bytes into episode 3

  const std::string path = Path("cut.pb");
  fs::copy_file(full, path);
  fs::resize_file(path, cut);
  Result<DemoFile> f = ReadDemoFile(path, &env_.spec());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_TRUE(f->truncated);
  EXPECT_EQ(f->episodes.size(), 3u);
  EXPECT_THAT(f->warning, HasSubstr("5 episodes"));
  EXPECT_THAT(f->warning, HasSubstr("3 complete"));
  EXPECT_EQ(f->episodes[2].SerializeAsString(), first[2].SerializeAsString());

  // Cut inside episode 3's checksum: the same.
  const auto cut_checksum = RecordSpans(ReadBytes(full))[4].end + 3;
  fs::copy_file(full, path, fs::copy_options::overwrite_existing);
  fs::resize_file(path, cut_checksum);
  f = ReadDemoFile(path, &env_.spec());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_TRUE(f->truncated);
  EXPECT_EQ(f->episodes.size(), 3u);
  EXPECT_THAT(f->warning, HasSubstr("3 complete"));

  // Cut inside episode 0's two-byte size prefix: no episode is complete.
  header.set_format(kDemoFormat);
  header.set_num_episodes(5);
  const size_t header_size = header.ByteSizeLong();
  ASSERT_LT(header_size, 128u);              // a one-byte prefix
  ASSERT_GE(first[0].ByteSizeLong(), 128u);  // a two-byte prefix
  fs::resize_file(path, 1 + header_size + 8 + 1);
  f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(f.status().message(), HasSubstr("none is complete"));
}

TEST_F(DemoFileTest, CutAtARecordBoundaryIsTruncationToo) {
  const std::string full = Path("full.pb");
  ASSERT_TRUE(WriteDemoFile(full, Header(), Record(5)).ok());
  std::vector<DemoEpisode> first = Record(2);
  const std::string two = Path("two.pb");
  ASSERT_TRUE(WriteDemoFile(two, Header(), first).ok());
  fs::resize_file(full, fs::file_size(two));
  Result<DemoFile> f = ReadDemoFile(full);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_TRUE(f->truncated);
  EXPECT_EQ(f->episodes.size(), 2u);
}

TEST_F(DemoFileTest, HeaderCutShortIsDataLoss) {
  const std::string path = Path("demos.pb");
  ASSERT_TRUE(WriteDemoFile(path, Header(), Record(1)).ok());
  const size_t checksum_at = RecordSpans(ReadBytes(path))[0].end;
  fs::resize_file(path, 6);
  Result<DemoFile> f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(f.status().message(), HasSubstr("header"));

  // Cut inside the header's checksum.
  ASSERT_TRUE(WriteDemoFile(path, Header(), Record(1)).ok());
  fs::resize_file(path, checksum_at + 4);
  f = ReadDemoFile(path);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(f.status().message(), HasSubstr("ends inside its header"));
}

TEST_F(DemoFileTest, EmptyAndMissingFilesAreErrors) {
  const std::string empty = Path("empty.pb");
  std::ofstream(empty).close();
  Result<DemoFile> f = ReadDemoFile(empty);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(f.status().message(), HasSubstr("empty"));

  f = ReadDemoFile(Path("missing.pb"));
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(f.status().message(), HasSubstr("missing.pb"));
}

TEST_F(DemoFileTest, WriteToMissingDirectoryFails) {
  const Status s = WriteDemoFile(Path("no/such/dir/demos.pb"), Header(), Record(1));
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("no/such/dir"));
}

}  // namespace
}  // namespace col::envsim
