// Limits on network shapes that configs are checked against before anything is allocated.
// Constants only: safe from any thread.
#pragma once

namespace col::learner::nn {

// The widest hidden layer a config may ask for: two layers of 8192 are 6.7e7 weights (268 MB
// with Adam's moments, per network); a typo like 100000 would otherwise end in std::bad_alloc.
inline constexpr int kMaxHiddenWidth = 8192;

}  // namespace col::learner::nn
