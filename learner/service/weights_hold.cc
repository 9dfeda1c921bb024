#include "learner/service/weights_hold.h"

namespace col::learner {

void WeightsHold::Published(Clock::time_point now) {
  out_since_ = now;
  waiting_ = false;
}

bool WeightsHold::Ready(Clock::time_point now, const std::function<bool()>& acknowledged) {
  if (max_hold_.count() <= 0 || !out_since_) return true;
  if (acknowledged()) {
    out_since_.reset();
    return true;
  }
  if (now - *out_since_ >= max_hold_) {
    ++timeouts_;
    return true;
  }
  if (!waiting_) {
    waiting_ = true;
    ++held_;
  }
  return false;
}

}  // namespace col::learner
