#include <gtest/gtest.h>

#include <limits>

#include <random>

#include "protocol/clock_sync.hpp"

namespace alight::protocol {
namespace {

// Two ClockSyncs exchanging heartbeats over a link with asymmetric random delays; the peer's
// clock runs `offset` ahead.
TEST(ClockSync, EstimatesOffsetAndRttFromTheFastestExchanges) {
  const int64_t offset = 123'456'789;  // ground = drone + offset
  ClockSync drone, ground;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int64_t> delay(200'000, 5'000'000);  // 0.2..5 ms one way
  int64_t t = 1'000'000'000;  // drone time
  for (int i = 0; i < 100; ++i) {
    const Heartbeat to_ground = drone.make_heartbeat(t);
    // Every tenth round trip is fast both ways, for the drone's pairing (d1 of i, d2 of i)
    // and the ground's (d2 of i, d1 of i + 1).
    const int64_t d1 = (i % 10 <= 1) ? 200'000 : delay(rng);
    t += d1;
    ground.on_heartbeat(to_ground, t + offset);
    t += 1'000'000;  // ground holds it 1 ms before its own heartbeat
    const Heartbeat to_drone = ground.make_heartbeat(t + offset);
    const int64_t d2 = (i % 10 == 0) ? 200'000 : delay(rng);
    t += d2;
    drone.on_heartbeat(to_drone, t);
    t += 50'000'000;
  }
  ASSERT_TRUE(drone.valid());
  ASSERT_TRUE(ground.valid());
  // The fastest exchanges had 0.2 ms each way, symmetric: the estimate is exact for them.
  EXPECT_NEAR(static_cast<double>(drone.offset_ns()), static_cast<double>(offset), 1000.0);
  EXPECT_NEAR(static_cast<double>(ground.offset_ns()), static_cast<double>(-offset), 1000.0);
  EXPECT_NEAR(static_cast<double>(drone.best_rtt_ns()), 400'000.0, 1000.0);
  EXPECT_EQ(drone.to_local_time(drone.to_peer_time(42)), 42);
}

TEST(ClockSync, NoEchoNoSampleAndBogusEchoIgnored) {
  ClockSync s;
  EXPECT_FALSE(s.on_heartbeat(Heartbeat{100, 0, 0}, 50));
  EXPECT_FALSE(s.valid());
  // An echo claiming to be from our future (a restart of ours) gives a negative RTT: ignored.
  EXPECT_FALSE(s.on_heartbeat(Heartbeat{100, 1'000'000, 0}, 500));
  EXPECT_FALSE(s.valid());
  const Heartbeat hb = s.make_heartbeat(700);
  EXPECT_EQ(hb.echo_time_ns, 100);
  EXPECT_EQ(hb.echo_hold_ns, 200);
}

// Stamps at the ends of int64: each difference would overflow (undefined behaviour, which the
// UBSan build reported); they are bogus samples and change nothing.
TEST(ClockSync, ExtremeStampsAreIgnoredWithoutOverflow) {
  constexpr int64_t lo = std::numeric_limits<int64_t>::min(), hi = std::numeric_limits<int64_t>::max();
  ClockSync s;
  const int64_t now = 1'000'000'000;
  for (const auto& hb : {Heartbeat{0, lo, 0}, Heartbeat{0, 1, lo}, Heartbeat{lo, 1, 0},
                         Heartbeat{0, hi, hi}, Heartbeat{lo, lo, lo}}) {
    EXPECT_FALSE(s.on_heartbeat(hb, now)) << hb.send_time_ns << " " << hb.echo_time_ns << " " << hb.echo_hold_ns;
  }
  EXPECT_FALSE(s.valid());
  EXPECT_TRUE(s.on_heartbeat(Heartbeat{now, now - 1000, 0}, now));
}

}  // namespace
}  // namespace alight::protocol
