#pragma once

#include <cstdint>

namespace alight::common {

// Keeps a warning that a peer can trigger per message from flooding the log: the first
// occurrence is logged, then at most one per period, each saying how many it stood for.
//
//   if (limiter.allow(now_ns)) spdlog::warn("... ({} like it not logged)", ..., limiter.take_suppressed());
class LogLimiter {
 public:
  explicit LogLimiter(int64_t period_ns = 1'000'000'000) : period_ns_(period_ns) {}

  // Counts one occurrence; true when it is to be logged now.
  bool allow(int64_t now_ns) {
    ++total_;
    if (logged_once_ && now_ns - last_ns_ < period_ns_) {
      ++suppressed_;
      return false;
    }
    logged_once_ = true;
    last_ns_ = now_ns;
    return true;
  }
  // The occurrences not logged since the last one that was; the count starts again.
  uint64_t take_suppressed() {
    const uint64_t n = suppressed_;
    suppressed_ = 0;
    return n;
  }
  uint64_t total() const { return total_; }

 private:
  int64_t period_ns_;
  int64_t last_ns_ = 0;
  bool logged_once_ = false;
  uint64_t suppressed_ = 0;
  uint64_t total_ = 0;
};

}  // namespace alight::common
