#pragma once

#include <algorithm>

namespace alight::common {

// Retry delays that double from min_s up to max_s; reset() after a success.
class Backoff {
 public:
  Backoff(double min_s, double max_s) : min_s_(min_s), max_s_(max_s), next_s_(min_s) {}
  double next_s() {
    const double d = next_s_;
    next_s_ = std::min(max_s_, next_s_ * 2);
    return d;
  }
  void reset() { next_s_ = min_s_; }

 private:
  double min_s_, max_s_, next_s_;
};

}  // namespace alight::common
