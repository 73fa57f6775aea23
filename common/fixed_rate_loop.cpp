#include "common/fixed_rate_loop.hpp"

#include <stdexcept>

namespace alight::common {

FixedRateLoop::FixedRateLoop(Clock& clock, Nanos period) : clock_(clock), period_(period) {
  if (period_ <= Nanos{0}) throw std::invalid_argument("FixedRateLoop: period must be positive");
}

LoopTick FixedRateLoop::wait_next() {
  LoopTick tick;
  const Nanos now = clock_.now();
  if (!started_) {
    started_ = true;
    next_ = now;
    first_wake_ = now;
    tick.dt = period_;
  } else {
    Nanos due = next_ + period_;
    uint64_t missed = 0;
    if (now > due) {
      // The work overran: skip every deadline already in the past rather than running late.
      missed = static_cast<uint64_t>((now - due) / period_) + 1;
      due += period_ * static_cast<int64_t>(missed);
      ++overruns_;
      skipped_ += missed;
    }
    tick.dt = due - next_;
    index_ += 1 + missed;
    next_ = due;
    clock_.sleep_until(next_);
    tick.skipped = missed;
  }
  tick.woke = clock_.now();
  tick.index = index_;
  tick.deadline = next_;
  last_wake_ = tick.woke;
  ++cycles_;
  jitter_.add((tick.woke - tick.deadline).count());
  return tick;
}

LoopStats FixedRateLoop::stats() const {
  LoopStats s;
  s.cycles = cycles_;
  s.overruns = overruns_;
  s.skipped = skipped_;
  const double span = to_seconds(last_wake_ - first_wake_);
  s.achieved_rate_hz = (cycles_ > 1 && span > 0) ? static_cast<double>(cycles_ - 1) / span : 0.0;
  s.jitter_p50_ns = jitter_.quantile(0.5);
  s.jitter_p99_ns = jitter_.quantile(0.99);
  s.jitter_max_ns = jitter_.max();
  return s;
}

}  // namespace alight::common
