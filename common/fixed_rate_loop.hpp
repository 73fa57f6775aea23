#pragma once

#include <cstdint>

#include "common/clock.hpp"
#include "common/histogram.hpp"

namespace alight::common {

struct LoopStats {
  uint64_t cycles = 0;          // deadlines that ran
  uint64_t overruns = 0;        // cycles whose work ran past the next deadline
  uint64_t skipped = 0;         // deadlines skipped because of those overruns (never run late)
  double achieved_rate_hz = 0;  // cycles / (last wake - first wake)
  int64_t jitter_p50_ns = 0;    // wake time minus deadline
  int64_t jitter_p99_ns = 0;
  int64_t jitter_max_ns = 0;
};

// One tick of a FixedRateLoop.
struct LoopTick {
  uint64_t index = 0;    // deadline number since start, counting skipped ones
  Nanos deadline{0};     // when this cycle was due
  Nanos woke{0};         // when wait_next() returned
  uint64_t skipped = 0;  // deadlines skipped just before this one
  Nanos dt{0};           // deadline minus the previous cycle's deadline (a multiple of period)
};

// A loop on absolute deadlines: next += period; sleep_until(next). A cycle whose
// work overran one or more deadlines does not make them up in a burst: they are counted as
// skipped and the loop resumes at the first deadline still in the future.
class FixedRateLoop {
 public:
  FixedRateLoop(Clock& clock, Nanos period);

  // Sleeps until the next deadline and returns it. The first call starts the schedule at now.
  LoopTick wait_next();

  LoopStats stats() const;
  Nanos period() const { return period_; }

 private:
  Clock& clock_;
  Nanos period_;
  bool started_ = false;
  uint64_t index_ = 0;
  Nanos next_{0};
  Nanos first_wake_{0};
  Nanos last_wake_{0};
  uint64_t cycles_ = 0;
  uint64_t overruns_ = 0;
  uint64_t skipped_ = 0;
  DurationHistogram jitter_;
};

}  // namespace alight::common
