#include "envsim/demo_file.h"

#include <fcntl.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>

#include "idl/checkpoint_file.h"

namespace col::envsim {
namespace {

namespace pio = google::protobuf::io;

std::string ErrnoText() { return std::strerror(errno); }

// Closes a file descriptor on scope exit.
class FdCloser {
 public:
  explicit FdCloser(int fd) : fd_(fd) {}
  ~FdCloser() {
    if (fd_ >= 0) ::close(fd_);
  }
  FdCloser(const FdCloser&) = delete;
  FdCloser& operator=(const FdCloser&) = delete;
  // Closes now; false (errno set) when close reports a failure.
  bool Close() {
    const int fd = fd_;
    fd_ = -1;
    return ::close(fd) == 0;
  }

 private:
  int fd_;
};

Status CheckCount(std::string_view field, size_t have, uint64_t expected, const std::string& why) {
  if (have == expected) return Status::Ok();
  return InvalidArgument(std::string(field) + " has " + std::to_string(have) +
                         " values, expected " + std::to_string(expected) + " (" + why + ")");
}

template <typename Field>
Status CheckFinite(std::string_view field, const Field& values, int per_step) {
  for (int i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values.Get(i))) {
      return InvalidArgument(std::string(field) + "[" + std::to_string(i) + "] is " +
                             std::to_string(values.Get(i)) + " (step " +
                             std::to_string(i / per_step) + "): values must be finite");
    }
  }
  return Status::Ok();
}

template <typename Field>
void AppendFloats(Field* field, std::span<const float> values) {
  for (float v : values) field->Add(v);
}

// Bytes of the FNV-1a 64 that follows every record of a col.demos.v2 file.
constexpr int64_t kChecksumBytes = 8;

// One length-delimited record: its size prefix, then its message.
struct RawRecord {
  std::string bytes;
  size_t body = 0;  // where the message starts in bytes

  bool ParseInto(google::protobuf::Message* message) const {
    return message->ParseFromArray(bytes.data() + body, static_cast<int>(bytes.size() - body));
  }
};

// A record of `message` as a v2 file holds it: size prefix, message, checksum.
bool AppendRecord(const google::protobuf::Message& message, std::string* out) {
  std::string body;
  if (!message.SerializeToString(&body)) return false;
  const auto size = static_cast<uint32_t>(body.size());
  std::string record(pio::CodedOutputStream::VarintSize32(size), '\0');
  pio::CodedOutputStream::WriteVarint32ToArray(size, reinterpret_cast<uint8_t*>(record.data()));
  record += body;
  const uint64_t sum = Fnv1a64(record);
  *out += record;
  for (int i = 0; i < kChecksumBytes; ++i) out->push_back(static_cast<char>(sum >> (8 * i)));
  return true;
}

// What reading one record found.
enum class RecordRead {
  kRecord,     // a complete record (and, when asked for, a checksum that matches it)
  kEnd,        // a clean end of file before the record
  kTruncated,  // the file ends inside the record (its size prefix, message or checksum)
  kCorrupt,    // a complete record too large to be a message
  kMismatch,   // a complete record whose checksum does not match its bytes
};

// Reads the checksum that follows `record` in a v2 file and compares it.
RecordRead ReadChecksum(pio::FileInputStream& in, int64_t file_size, const RawRecord& record) {
  if (in.ByteCount() + kChecksumBytes > file_size) return RecordRead::kTruncated;
  pio::CodedInputStream coded(&in);
  uint64_t stored = 0;
  if (!coded.ReadLittleEndian64(&stored)) return RecordRead::kTruncated;
  return stored == Fnv1a64(record.bytes) ? RecordRead::kRecord : RecordRead::kMismatch;
}

// Reads one record at the current position of `in`, a file of `file_size` bytes,
// and with `checksummed` the checksum after it. The prefix is kept in its
// canonical encoding (what every writer writes), which the checksum covers. A
// fresh CodedInputStream per record (as protobuf's delimited_message_util does)
// keeps the 2 GiB per-stream limit per record, and its destructor backs `in` up
// to the end of what it read, so in.ByteCount() is the file offset.
RecordRead ReadRecord(pio::FileInputStream& in, int64_t file_size, bool checksummed,
                      RawRecord* record) {
  const int64_t start = in.ByteCount();
  if (start >= file_size) return RecordRead::kEnd;
  {
    pio::CodedInputStream coded(&in);
    uint32_t size = 0;
    if (!coded.ReadVarint32(&size)) return RecordRead::kTruncated;
    if (start + coded.CurrentPosition() + static_cast<int64_t>(size) > file_size) {
      return RecordRead::kTruncated;
    }
    if (size > static_cast<uint32_t>(std::numeric_limits<int>::max())) return RecordRead::kCorrupt;
    record->body = pio::CodedOutputStream::VarintSize32(size);
    record->bytes.resize(record->body + size);
    uint8_t* bytes = reinterpret_cast<uint8_t*>(record->bytes.data());
    pio::CodedOutputStream::WriteVarint32ToArray(size, bytes);
    if (!coded.ReadRaw(bytes + record->body, static_cast<int>(size))) {
      return RecordRead::kTruncated;
    }
  }
  return checksummed ? ReadChecksum(in, file_size, *record) : RecordRead::kRecord;
}

}  // namespace

Status ValidateDemoEpisode(const DemoEpisode& e, const EnvSpec& spec) {
  const uint64_t n = e.num_steps();
  if (n == 0) return InvalidArgument("num_steps is 0");
  if (spec.max_episode_steps() > 0 && n > spec.max_episode_steps()) {
    return InvalidArgument("num_steps " + std::to_string(n) + " exceeds max_episode_steps " +
                           std::to_string(spec.max_episode_steps()) + " of env " + spec.name());
  }
  const std::string steps = std::to_string(n) + " steps";
  const std::string obs_why = steps + " x obs_dim " + std::to_string(spec.obs_dim());
  const std::string act_why = steps + " x action_dim " + std::to_string(spec.action_dim());
  COL_RETURN_IF_ERROR(CheckCount("obs", e.obs_size(), n * spec.obs_dim(), obs_why));
  COL_RETURN_IF_ERROR(CheckCount("action", e.action_size(), n * spec.action_dim(), act_why));
  COL_RETURN_IF_ERROR(CheckCount("reward", e.reward_size(), n, "one per step"));
  COL_RETURN_IF_ERROR(CheckCount("next_obs", e.next_obs_size(), n * spec.obs_dim(), obs_why));
  COL_RETURN_IF_ERROR(CheckCount("terminal", e.terminal_size(), n, "one per step"));
  COL_RETURN_IF_ERROR(CheckCount("truncated", e.truncated_size(), n, "one per step"));
  const int obs_dim = static_cast<int>(spec.obs_dim());
  COL_RETURN_IF_ERROR(CheckFinite("obs", e.obs(), obs_dim));
  COL_RETURN_IF_ERROR(CheckFinite("action", e.action(), static_cast<int>(spec.action_dim())));
  COL_RETURN_IF_ERROR(CheckFinite("reward", e.reward(), 1));
  COL_RETURN_IF_ERROR(CheckFinite("next_obs", e.next_obs(), obs_dim));
  if (!std::isfinite(e.episode_return())) {
    return InvalidArgument("episode_return is " + std::to_string(e.episode_return()) +
                           ": values must be finite");
  }
  for (int t = 0; t + 1 < static_cast<int>(n); ++t) {
    if (e.terminal(t) || e.truncated(t)) {
      return InvalidArgument(std::string(e.terminal(t) ? "terminal" : "truncated") + "[" +
                             std::to_string(t) + "] is set before the last step " +
                             std::to_string(n - 1) + ": an episode ends at its last step");
    }
  }
  if (e.terminal(static_cast<int>(n - 1)) && e.truncated(static_cast<int>(n - 1))) {
    return InvalidArgument("terminal and truncated are both set on the last step " +
                           std::to_string(n - 1));
  }
  return Status::Ok();
}

Status WriteDemoFile(const std::string& path, const DemoFileHeader& header_in,
                     const std::vector<DemoEpisode>& episodes) {
  const Result<EnvironmentSpec> spec = EnvironmentSpec::FromProto(header_in.env());
  if (!spec.ok()) return spec.status().WithContext(path + ": header");
  for (size_t i = 0; i < episodes.size(); ++i) {
    const Status s = ValidateDemoEpisode(episodes[i], header_in.env());
    if (!s.ok()) return s.WithContext(path + ": episode " + std::to_string(i));
  }
  DemoFileHeader header = header_in;
  header.set_format(kDemoFormat);
  header.set_num_episodes(static_cast<uint32_t>(episodes.size()));

  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Unavailable(tmp + ": cannot create: " + ErrnoText());
  FdCloser closer(fd);
  bool ok = true;
  int write_errno = 0;
  {
    pio::FileOutputStream raw(fd);
    {
      pio::CodedOutputStream out(&raw);
      std::string record;
      auto put = [&out, &record](const google::protobuf::Message& m) {
        record.clear();
        if (!AppendRecord(m, &record)) return false;
        out.WriteRaw(record.data(), static_cast<int>(record.size()));
        return true;
      };
      ok = put(header);
      for (size_t i = 0; ok && i < episodes.size(); ++i) ok = put(episodes[i]);
      ok = ok && !out.HadError();
    }
    ok = raw.Flush() && ok;
    write_errno = raw.GetErrno();
  }
  if (ok && ::fsync(fd) != 0) {
    ok = false;
    write_errno = errno;
  }
  if (!closer.Close() && ok) {
    ok = false;
    write_errno = errno;
  }
  if (!ok) {
    ::unlink(tmp.c_str());
    return Unavailable(tmp + ": write failed: " +
                       (write_errno != 0 ? std::strerror(write_errno) : "serialisation failed"));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string rename_err = ErrnoText();
    ::unlink(tmp.c_str());
    return Unavailable(path + ": cannot rename " + tmp + " over it: " + rename_err);
  }
  return Status::Ok();
}

Result<DemoFile> ReadDemoFile(const std::string& path, const EnvironmentSpec* expect) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return NotFound(path + ": no such demonstration file");
    return Unavailable(path + ": cannot open: " + ErrnoText());
  }
  FdCloser closer(fd);
  struct stat st {};
  if (::fstat(fd, &st) != 0) return Unavailable(path + ": cannot stat: " + ErrnoText());
  if (!S_ISREG(st.st_mode)) return InvalidArgument(path + ": not a regular file");
  const int64_t file_size = st.st_size;
  if (file_size == 0) return DataLoss(path + ": file is empty (no demonstration header)");

  pio::FileInputStream in(fd);
  DemoFile file;
  RawRecord record;
  // The format is in the header, so its checksum (v2) is read once it parsed.
  switch (ReadRecord(in, file_size, /*checksummed=*/false, &record)) {
    case RecordRead::kRecord:
      break;
    case RecordRead::kEnd:
    case RecordRead::kTruncated:
      return DataLoss(path + ": file ends inside its header (" + std::to_string(file_size) +
                      " bytes)");
    case RecordRead::kCorrupt:
    case RecordRead::kMismatch:
      return DataLoss(path + ": header does not parse: not a col demonstration file");
  }
  if (!record.ParseInto(&file.header)) {
    return DataLoss(path + ": header does not parse: not a col demonstration file");
  }
  const bool checksummed = file.header.format() == kDemoFormat;
  if (!checksummed && file.header.format() != kDemoFormatV1) {
    return InvalidArgument(path + ": header format is '" + file.header.format() + "', expected '" +
                           kDemoFormat + "'");
  }
  if (checksummed) {
    switch (ReadChecksum(in, file_size, record)) {
      case RecordRead::kRecord:
        break;
      case RecordRead::kMismatch:
        return DataLoss(path + ": header: checksum does not match (the file is damaged)");
      default:
        return DataLoss(path + ": file ends inside its header (" + std::to_string(file_size) +
                        " bytes)");
    }
  }
  const Result<EnvironmentSpec> spec = EnvironmentSpec::FromProto(file.header.env());
  if (!spec.ok()) return spec.status().WithContext(path + ": header");
  if (expect != nullptr) {
    const Status s = expect->CheckCompatible(file.header.env());
    if (!s.ok()) return s.WithContext(path);
  }

  const uint32_t expected = file.header.num_episodes();
  file.episodes.reserve(std::min<uint32_t>(expected, 1u << 16));
  for (uint64_t i = 0;; ++i) {
    const std::string where = path + ": episode " + std::to_string(i);
    const RecordRead r = ReadRecord(in, file_size, checksummed, &record);
    if (r == RecordRead::kEnd) break;
    if (r == RecordRead::kTruncated) {
      file.truncated = true;
      break;
    }
    // Damage in the middle of a file is an error, not a shorter file: loading the
    // episodes around it would silently train on part of the data.
    if (r == RecordRead::kMismatch) {
      return DataLoss(where + ": checksum does not match (the file is damaged)");
    }
    DemoEpisode episode;
    if (r != RecordRead::kRecord || !record.ParseInto(&episode)) {
      return DataLoss(where + ": record does not parse (corrupt)");
    }
    if (i >= expected) {
      return DataLoss(where + ": the header says the file holds " + std::to_string(expected) +
                      " episodes, found more");
    }
    const Status s = ValidateDemoEpisode(episode, file.header.env());
    if (!s.ok()) return s.WithContext(where);
    file.episodes.push_back(std::move(episode));
  }
  if (in.GetErrno() != 0) {
    errno = in.GetErrno();
    return Unavailable(path + ": read failed: " + ErrnoText());
  }
  if (file.episodes.size() < expected) {
    file.truncated = true;
    if (file.episodes.empty()) {
      return DataLoss(path + ": truncated: the header says " + std::to_string(expected) +
                      " episodes, none is complete");
    }
    file.warning = path + ": truncated: the header says " + std::to_string(expected) +
                   " episodes, loaded the " + std::to_string(file.episodes.size()) +
                   " complete ones";
  } else if (file.truncated) {
    // All announced episodes loaded but trailing bytes are a partial record.
    file.warning = path + ": " + std::to_string(file.episodes.size()) +
                   " episodes loaded; trailing bytes after them are a partial record";
  }
  if (!checksummed) {
    if (!file.warning.empty()) file.warning += "; ";
    file.warning += path + ": format " + kDemoFormatV1 +
                    ": its records carry no checksum, so damage inside them cannot be detected "
                    "(col writes " +
                    kDemoFormat + " now)";
  }
  return file;
}

Result<DemoEpisode> RecordEpisode(Environment& env, Expert& expert, uint64_t seed) {
  const EnvironmentSpec& spec = env.spec();
  std::vector<float> obs(static_cast<size_t>(spec.obs_dim));
  std::vector<float> next(obs.size());
  std::vector<float> action(static_cast<size_t>(spec.action_dim));
  const int limit = spec.max_episode_steps > 0 ? spec.max_episode_steps : 1'000'000;

  DemoEpisode e;
  e.set_seed(seed);
  env.Reset(seed, obs);
  expert.Reset(seed);
  double episode_return = 0.0;
  for (int t = 0;; ++t) {
    if (t >= limit) {
      return Internal("env " + spec.name + " did not end within " + std::to_string(limit) +
                      " steps (seed " + std::to_string(seed) + ")");
    }
    expert.Act(obs, action);
    for (int j = 0; j < spec.action_dim; ++j) {
      action[j] = std::clamp(action[j], spec.action_low[j], spec.action_high[j]);
    }
    const StepResult r = env.Step(action, next);
    AppendFloats(e.mutable_obs(), obs);
    AppendFloats(e.mutable_action(), action);
    e.add_reward(r.reward);
    AppendFloats(e.mutable_next_obs(), next);
    e.add_terminal(r.terminated);
    e.add_truncated(r.truncated && !r.terminated);
    episode_return += r.reward;
    if (r.terminated || r.truncated) {
      e.set_end(r.end);
      break;
    }
    obs.swap(next);
  }
  e.set_num_steps(static_cast<uint32_t>(e.reward_size()));
  e.set_episode_return(episode_return);
  const Status s = ValidateDemoEpisode(e, spec.ToProto());
  if (!s.ok()) {
    return Internal("env " + spec.name + " seed " + std::to_string(seed) +
                    ": recorded episode is invalid: " + s.message());
  }
  return e;
}

}  // namespace col::envsim
