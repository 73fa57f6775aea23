#pragma once

#include <chrono>
#include <cstdint>

namespace alight::common {

// A point on one clock's time line, in nanoseconds since that clock's own epoch. Which clock a
// value belongs to is part of its name (capture_time_ns is on the drone's clock, and so on).
using Nanos = std::chrono::nanoseconds;

inline double to_seconds(Nanos d) { return std::chrono::duration<double>(d).count(); }
inline Nanos from_seconds(double s) {
  return std::chrono::duration_cast<Nanos>(std::chrono::duration<double>(s));
}

// The only way code reads "now": injected at the composition root so that tests
// and the simulator own time.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual Nanos now() const = 0;
  // Returns once now() >= deadline (at once if the deadline has passed).
  virtual void sleep_until(Nanos deadline) = 0;
};

// std::chrono::steady_clock: monotonic, not affected by wall-clock changes.
class SteadyClock final : public Clock {
 public:
  Nanos now() const override;
  void sleep_until(Nanos deadline) override;
};

// A clock that moves only when told to; sleep_until jumps to the deadline. For tests and
// lockstep simulation.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(Nanos start = Nanos{0}) : now_(start) {}
  Nanos now() const override { return now_; }
  void sleep_until(Nanos deadline) override;
  void advance(Nanos d) { now_ += d; }
  void set(Nanos t) { now_ = t; }

 private:
  Nanos now_;
};

}  // namespace alight::common
