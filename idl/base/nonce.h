// Process nonces: a random non-zero 64-bit value a process draws at start, so its
// peers tell a restarted process from the one before (TransitionChunk.incarnation,
// InsertCredit.replay_incarnation). Safe from any thread.
#pragma once

#include <cstdint>

namespace col {

// A fresh non-zero random value (std::random_device).
uint64_t NewNonce();

}  // namespace col
