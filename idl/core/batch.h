// A sampled batch in structure-of-arrays form: what a learner trains on,
// whether it came from the in-process replay or over DDS (SampleBatch); shared
// vocabulary of the replay and the learner.
// A plain value: not thread-safe to mutate concurrently.
#pragma once

#include <cstdint>
#include <vector>

#include "idl/base/status.h"
#include "idl/proto/replay.pb.h"

namespace col {

struct Batch {
  int size = 0;
  int obs_dim = 0;
  int action_dim = 0;
  std::vector<float> obs;                // size * obs_dim, row-major
  std::vector<float> action;             // size * action_dim
  std::vector<float> reward;             // size
  std::vector<float> next_obs;           // size * obs_dim
  std::vector<uint8_t> terminal;         // size, 1 = terminal state (no bootstrap)
  std::vector<uint8_t> truncated;        // size, 1 = ended by the time limit
  std::vector<uint64_t> item_id;         // size, replay-wide ids (for priority updates)
  std::vector<BufferKind> buffer;        // size, BUFFER_EXPERT or BUFFER_AGENT
  std::vector<float> probability;        // size, probability each item was drawn with
  std::vector<float> weight;             // size, importance weights (1 when not prioritized)
  std::vector<uint64_t> policy_version;  // size, policy that acted (0 for demonstrations)
  // The actor and its episode of each row: size values from the queue selector
  // (on-policy learners rebuild episodes from them), empty from the others.
  std::vector<uint32_t> actor_id;
  std::vector<uint64_t> episode_id;

  // Sizes every array for `n` rows of the given dims (actor_id and episode_id
  // are left empty).
  void Resize(int n, int obs_dim_, int action_dim_);
  // Number of rows from the expert buffer.
  int CountExpert() const;
};

// Fills `out`'s data fields from `batch` (learner_id, request_id and the replay
// totals are the caller's to set).
void BatchToProto(const Batch& batch, SampleBatch* out);

// Converts a received SampleBatch. InvalidArgument names the field whose length
// does not match batch_size x dims, and a non-empty `error` comes back as
// Unavailable carrying the replay's reason.
Result<Batch> BatchFromProto(const SampleBatch& proto);

}  // namespace col
