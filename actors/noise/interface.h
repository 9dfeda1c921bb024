// Exploration noise added to a deterministic policy's actions. An ActionNoise
// is seeded and deterministic per seed; not thread-safe: one per actor thread.
// The caller adds the sample to the action and clips it to the action bounds.
#pragma once

#include <span>

namespace col::actors {

class ActionNoise {
 public:
  virtual ~ActionNoise() = default;

  // Starts a new episode (clears any temporal state).
  virtual void Reset() = 0;

  // Writes one noise vector of out.size() (= the action dim) values.
  virtual void Sample(std::span<float> out) = 0;
};

}  // namespace col::actors
