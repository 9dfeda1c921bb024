// ChunkAdder packs an actor's steps into TransitionChunks (Acme's Adder) and hands
// each finished chunk to a sink: the in-process replay table in col-train, a DDS
// writer in col-actor. Not thread-safe: one owner (the actor's stepping thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "envsim/environment.h"
#include "idl/base/status.h"
#include "idl/proto/transitions.pb.h"

namespace col::actors {

struct AdderConfig {
  int chunk_steps = 64;  // a chunk is sent when it holds this many steps
  // A partial chunk older than this is sent by FlushIfDue (bounds the delay to the replay).
  std::chrono::milliseconds flush_period{200};
  // Stamped on every chunk (TransitionChunk.incarnation): a nonce of this actor
  // process, so the replay tells a restarted actor from a retransmit. 0 = unset
  // (in-process runs); col-actor sets NewIncarnation().
  uint64_t incarnation = 0;
};

// A fresh non-zero random incarnation nonce (std::random_device).
uint64_t NewIncarnation();

// One environment step as the adder sees it.
struct Step {
  std::span<const float> obs;
  std::span<const float> action;
  float reward = 0.0f;
  std::span<const float> next_obs;
  bool terminal = false;
  bool truncated = false;
  uint64_t policy_version = 0;
};

class ChunkAdder {
 public:
  using Sink = std::function<Status(TransitionChunk&&)>;

  // `slots` is the number of environments the actor steps (one open chunk each).
  ChunkAdder(uint32_t actor_id, const EnvironmentSpec& spec, int slots, AdderConfig config,
             Sink sink);
  ChunkAdder(const ChunkAdder&) = delete;
  ChunkAdder& operator=(const ChunkAdder&) = delete;

  // Appends a step of episode `episode_id` in env slot `slot`. The chunk is sent
  // when it is full or the step ends the episode. A step whose policy version
  // differs from the open chunk's first step is recorded per step
  // (step_policy_version), never silently merged. Returns the sink's error.
  Status Add(int slot, uint64_t episode_id, const Step& step);

  // A step of episode `episode_id` in `slot` that goes elsewhere (a pilot's
  // step, to the expert buffer): sends the open chunk (its steps precede this
  // one) and advances the episode's step index past it, so the next chunk's
  // first_step is the true index in the episode and no chunk spans the gap.
  // `*index` gets the skipped step's index in its episode (also on an error,
  // which is the sink's).
  Status Skip(int slot, uint64_t episode_id, uint32_t* index);

  // Sends every partial chunk older than flush_period.
  Status FlushIfDue(std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());
  // Sends every partial chunk (shutdown, before a checkpoint).
  Status Flush();

  uint64_t chunks_sent() const { return sequence_; }
  // Continues the chunk sequence after a restart (the replay drops repeated sequences).
  void set_next_sequence(uint64_t sequence) { sequence_ = sequence; }
  uint64_t steps_sent() const { return steps_sent_; }
  // Steps added so far: sent, or waiting in an open chunk.
  uint64_t steps_added() const { return steps_added_; }

 private:
  struct Open {
    TransitionChunk chunk;
    bool active = false;
    uint32_t next_step = 0;  // step index within the episode of the next Add
    uint64_t episode_id = 0;
    std::chrono::steady_clock::time_point opened;
  };
  Status Send(Open& open);

  const uint32_t actor_id_;
  const EnvironmentSpec spec_;
  const EnvSpec spec_proto_;
  const AdderConfig config_;
  Sink sink_;
  std::vector<Open> open_;
  uint64_t sequence_ = 0;
  uint64_t steps_sent_ = 0;
  uint64_t steps_added_ = 0;
};

}  // namespace col::actors
