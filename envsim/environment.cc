#include "envsim/environment.h"

#include <cmath>

namespace col::envsim {

const char* EndReasonName(EndReason end) {
  switch (end) {
    case END_LANDED:
      return "landed";
    case END_CRASHED:
      return "crashed";
    case END_OUT_OF_BOUNDS:
      return "out_of_bounds";
    case END_TIME_LIMIT:
      return "time_limit";
    case END_UNSTABLE:
      return "unstable";
    case END_ABORTED:
      return "aborted";
    default:
      return "unspecified";
  }
}

}  // namespace col::envsim
