// Demonstration files: writing, reading with full validation, and recording one
// expert episode. A file is a DemoFileHeader followed by DemoEpisode records,
// each length-delimited (a varint byte count, then the message) and, in format
// col.demos.v2, followed by the FNV-1a 64 of the record's bytes (its size prefix
// and message; 8 bytes, little-endian), so damage inside a record is an error
// rather than silently different data. col.demos.v1 files (no checksums) are still
// read. See idl/proto/demos.proto. These are free functions on plain values: safe
// to call from several threads on different files; RecordEpisode uses the env and
// expert it is given, which have one owner.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "envsim/environment.h"
#include "envsim/expert.h"
#include "idl/base/status.h"
#include "idl/proto/demos.pb.h"

namespace col::envsim {

// The format string of the files WriteDemoFile writes: every record carries a checksum.
inline constexpr char kDemoFormat[] = "col.demos.v2";
// The first format, without checksums; ReadDemoFile still reads it, with a warning.
inline constexpr char kDemoFormatV1[] = "col.demos.v1";

// A demonstration file as read back.
struct DemoFile {
  DemoFileHeader header;
  std::vector<DemoEpisode> episodes;  // every complete, valid episode, in file order
  bool truncated = false;             // the file ended before header.num_episodes() episodes
  // Set when truncated (how many episodes were expected and loaded) and when the
  // file is col.demos.v1 (its records carry no checksum); both are joined by "; ".
  // Callers log it when it is not empty.
  std::string warning;
};

// Writes `header` (with format set to kDemoFormat and num_episodes to
// episodes.size(); every other field is the caller's) and `episodes` to `path`.
// The data goes to a temporary file next to `path` that is renamed over it, so a
// reader never sees a half-written file. Episodes are validated first against
// header.env(); InvalidArgument names the episode and field and nothing is written.
Status WriteDemoFile(const std::string& path, const DemoFileHeader& header,
                     const std::vector<DemoEpisode>& episodes);

// Reads and validates `path` (col.demos.v2, or v1 with a warning): the header's
// format and env spec (and, when `expect` is given, its compatibility with it),
// and for every episode the array lengths against num_steps and the spec's dims,
// the finiteness of every value, and the end flags (terminal/truncated only on the
// last step, never both). Errors name the file, the episode (0-based, in file
// order) and the field: "demos.pb: episode 3: next_obs has 120 values, expected
// 128 (16 steps x obs_dim 8)". In a v2 file a record whose checksum does not match
// is DataLoss naming the record ("demos.pb: episode 3: checksum does not match
// ..."), wherever it is: damage is not truncation, and nothing is returned. A file
// cut short (it ends inside a record or its checksum, or before num_episodes
// episodes) returns the complete episodes before the cut with truncated = true and
// a warning; if no episode is complete that is DataLoss. NotFound when the file
// does not exist.
Result<DemoFile> ReadDemoFile(const std::string& path, const EnvironmentSpec* expect = nullptr);

// Checks one episode against `spec` as ReadDemoFile does; the error names the
// field but not the file or episode (callers add that context).
Status ValidateDemoEpisode(const DemoEpisode& episode, const EnvSpec& spec);

// Runs one episode of `env` with `expert` from Reset(seed) to its end (terminated
// or truncated) and returns it. The recorded actions are the expert's, clipped to
// the action bounds (what the environment applied). Internal error when the
// environment produces a non-finite value or does not end within its time limit.
Result<DemoEpisode> RecordEpisode(Environment& env, Expert& expert, uint64_t seed);

}  // namespace col::envsim
