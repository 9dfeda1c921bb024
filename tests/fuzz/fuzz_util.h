// Helpers shared by the libFuzzer targets of tests/fuzz: a scratch file for
// decoders that read a path, and quiet logging (a rejected input logs a warning,
// which would otherwise be most of a fuzz run's time), and the checkpoint
// envelope around a fuzzed payload. A FuzzFile belongs to one
// fuzzing thread (libFuzzer runs a target on one thread per process).
#pragma once

#include <google/protobuf/stubs/logging.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "idl/checkpoint_file.h"
#include "idl/proto/checkpoint.pb.h"

namespace col::fuzz {

// Turns logging off for the whole fuzz process: spdlog's, and protobuf's own
// (an invalid UTF-8 string field logs an ERROR line per parse).
inline void QuietLogging() {
  spdlog::set_level(spdlog::level::off);
  google::protobuf::SetLogHandler(
      [](google::protobuf::LogLevel, const char*, int, const std::string&) {});
}

// One file per process, rewritten with each input: in /dev/shm when there is
// one (no disk traffic at 10^4 inputs/s), else the temp directory. Removed in
// the destructor.
class FuzzFile {
 public:
  explicit FuzzFile(const std::string& name) {
    const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm")
                                          ? std::filesystem::path("/dev/shm")
                                          : std::filesystem::temp_directory_path();
    path_ = (dir / ("col_fuzz_" + std::to_string(::getpid()) + "_" + name)).string();
  }
  ~FuzzFile() { std::remove(path_.c_str()); }
  FuzzFile(const FuzzFile&) = delete;
  FuzzFile& operator=(const FuzzFile&) = delete;

  // Replaces the file's contents with data[0, size); returns its path.
  const std::string& Write(std::string_view bytes) {
    return Write(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  }
  const std::string& Write(const uint8_t* data, size_t size) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f == nullptr) std::abort();  // the harness, not the code under test, is broken
    if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path_;
  }

 private:
  std::string path_;
};

// The bytes of a well-formed checkpoint file (idl/checkpoint_file.h) holding
// `payload` under `format`, checksum right: lets a target reach the payload's
// decoder, which a random checksum would almost never let through.
inline std::string CheckpointBytes(const std::string& format, std::string_view payload) {
  CheckpointEnvelope envelope;
  envelope.set_format(format);
  envelope.set_payload(std::string(payload));
  envelope.set_checksum(Fnv1a64(payload));
  return envelope.SerializeAsString();
}

// The checkpoint targets' input: byte 0 is the mode, the rest the body. An even
// mode byte means the body is the whole file; an odd one, that the body is the
// payload, put in a correct envelope by CheckpointBytes. Returns the file's bytes.
inline std::string CheckpointInput(const std::string& format, const uint8_t* data, size_t size) {
  if (size == 0) return {};
  const std::string_view body(reinterpret_cast<const char*>(data + 1), size - 1);
  if (data[0] % 2 == 0) return std::string(body);
  return CheckpointBytes(format, body);
}

}  // namespace col::fuzz
