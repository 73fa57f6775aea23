#include <gtest/gtest.h>
#include <thread>

#include "common/clock.hpp"
#include "common/fixed_rate_loop.hpp"
#include "common/realtime.hpp"

namespace alight::common {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;

TEST(ManualClock, SleepUntilJumpsForwardOnly) {
  ManualClock c(milliseconds(10));
  c.sleep_until(milliseconds(25));
  EXPECT_EQ(c.now(), milliseconds(25));
  c.sleep_until(milliseconds(5));
  EXPECT_EQ(c.now(), milliseconds(25));
  c.advance(milliseconds(1));
  EXPECT_EQ(c.now(), milliseconds(26));
}

TEST(FixedRateLoop, RejectsNonPositivePeriod) {
  ManualClock c;
  EXPECT_THROW(FixedRateLoop(c, Nanos{0}), std::invalid_argument);
}

TEST(FixedRateLoop, RunsOnAbsoluteDeadlines) {
  ManualClock c(milliseconds(100));
  FixedRateLoop loop(c, milliseconds(5));
  const LoopTick first = loop.wait_next();
  EXPECT_EQ(first.deadline, milliseconds(100));
  for (int i = 1; i <= 10; ++i) {
    c.advance(microseconds(1200));  // work shorter than the period
    const LoopTick t = loop.wait_next();
    EXPECT_EQ(t.index, static_cast<uint64_t>(i));
    // Deadlines are start + i * period regardless of how long the work took.
    EXPECT_EQ(t.deadline, milliseconds(100) + i * milliseconds(5));
    EXPECT_EQ(t.woke, t.deadline);
    EXPECT_EQ(t.skipped, 0u);
    EXPECT_EQ(t.dt, milliseconds(5));
  }
  const LoopStats s = loop.stats();
  EXPECT_EQ(s.cycles, 11u);
  EXPECT_EQ(s.overruns, 0u);
  EXPECT_EQ(s.skipped, 0u);
  EXPECT_NEAR(s.achieved_rate_hz, 200.0, 1e-9);
  EXPECT_EQ(s.jitter_max_ns, 0);
}

TEST(FixedRateLoop, OverrunSkipsMissedDeadlinesInsteadOfBursting) {
  ManualClock c;
  FixedRateLoop loop(c, milliseconds(10));
  loop.wait_next();                  // deadline 0
  c.advance(milliseconds(25));       // work overran: deadlines 10 and 20 are gone
  const LoopTick t = loop.wait_next();
  EXPECT_EQ(t.skipped, 2u);
  EXPECT_EQ(t.index, 3u);
  EXPECT_EQ(t.deadline, milliseconds(30));
  EXPECT_EQ(t.dt, milliseconds(30));
  EXPECT_EQ(c.now(), milliseconds(30));
  // The next cycle is a whole period later, not immediately (no burst to catch up).
  const LoopTick u = loop.wait_next();
  EXPECT_EQ(u.deadline, milliseconds(40));
  EXPECT_EQ(u.skipped, 0u);
  const LoopStats s = loop.stats();
  EXPECT_EQ(s.overruns, 1u);
  EXPECT_EQ(s.skipped, 2u);
  EXPECT_EQ(s.cycles, 3u);
}

TEST(FixedRateLoop, WorkEndingExactlyOnTheDeadlineIsNotAnOverrun) {
  ManualClock c;
  FixedRateLoop loop(c, milliseconds(10));
  loop.wait_next();
  c.advance(milliseconds(10));
  const LoopTick t = loop.wait_next();
  EXPECT_EQ(t.skipped, 0u);
  EXPECT_EQ(loop.stats().overruns, 0u);
}

// A clock whose sleeps overshoot by a scripted amount, as a loaded OS scheduler does.
class LateClock final : public Clock {
 public:
  Nanos now() const override { return now_; }
  void sleep_until(Nanos d) override {
    now_ = std::max(now_, d) + microseconds(lateness_us_[i_++ % lateness_us_.size()]);
  }
  Nanos now_{0};
  std::vector<int> lateness_us_;
  size_t i_ = 0;
};

TEST(FixedRateLoop, JitterStatisticsReflectLateWakeups) {
  LateClock c;
  // 98 wakes 10 us late, one 500 us late, one 2000 us late.
  for (int i = 0; i < 98; ++i) c.lateness_us_.push_back(10);
  c.lateness_us_.push_back(500);
  c.lateness_us_.push_back(2000);
  FixedRateLoop loop(c, milliseconds(5));
  loop.wait_next();  // start: no sleep, zero jitter
  for (int i = 0; i < 100; ++i) loop.wait_next();
  const LoopStats s = loop.stats();
  EXPECT_EQ(s.overruns, 0u);
  EXPECT_NEAR(static_cast<double>(s.jitter_p50_ns), 10e3, 10e3 / 16);
  EXPECT_NEAR(static_cast<double>(s.jitter_p99_ns), 500e3, 500e3 / 16);
  EXPECT_EQ(s.jitter_max_ns, 2000000);
}

TEST(FixedRateLoop, SteadyClockHoldsItsRateRoughly) {
  // Only that the real clock path works: timing figures belong to the benchmark.
  SteadyClock c;
  FixedRateLoop loop(c, milliseconds(2));
  const Nanos start = c.now();
  for (int i = 0; i < 5; ++i) loop.wait_next();
  EXPECT_GE(c.now() - start, milliseconds(8));
}

}  // namespace
}  // namespace alight::common

namespace alight::common {
namespace {

TEST(Realtime, ARefusalSaysWhatFailedAndHowToAllowIt) {
  // No SCHED_FIFO priority 1000 exists, whoever runs the test.
  std::string problem;
  std::thread t([&] { problem = make_realtime(1000, false); });
  t.join();
  EXPECT_NE(problem.find("SCHED_FIFO priority 1000 refused"), std::string::npos) << problem;
  EXPECT_NE(problem.find("CAP_SYS_NICE"), std::string::npos) << problem;
}

}  // namespace
}  // namespace alight::common
