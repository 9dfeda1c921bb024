// Generalized advantage estimation over complete trajectories, as the authors'
// process_samples: returns are discounted reward sums to the episode's end (no
// bootstrap); TD residuals bootstrap a time-limit end with the last state's
// value and a terminal end with 0; advantages are the (gamma lambda)-discounted
// sums of the residuals. Then whitening. Free functions on values: thread-safe
// for distinct arguments.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "idl/base/status.h"

namespace col::learner {

// One trajectory in a batch of consecutive rows [begin, end).
struct Episode {
  int begin = 0;
  int end = 0;
  bool terminal = false;  // ended in a terminal state (else by the time limit)
};

// Splits rows into the episodes they form, each ending at a row with its
// terminal or truncated flag set. InvalidArgument when the last row ends no
// episode (DAPG trains on complete trajectories only).
Result<std::vector<Episode>> SplitEpisodes(const std::vector<uint8_t>& terminal,
                                           const std::vector<uint8_t>& truncated);

struct Advantages {
  Eigen::VectorXd advantage;  // GAE(gamma, lambda), per row
  Eigen::VectorXd returns;    // discounted return to the episode's end, per row
};

// REQUIRES: rewards and values have one value per row the episodes cover.
Advantages ComputeGae(const Eigen::VectorXd& rewards, const Eigen::VectorXd& values,
                      const std::vector<Episode>& episodes, double gamma, double lambda);

// (x - mean) / (std + 1e-6), the population std (the authors' whitening).
Eigen::VectorXd Whiten(const Eigen::VectorXd& x);

}  // namespace col::learner
