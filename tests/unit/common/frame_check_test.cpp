// The check that the autopilot's local frame is the mocap's: it says nothing on too few poses,
// agrees on the same flight seen by both with a little noise and lag, and gives the offset and
// the turn where the autopilot's frame is moved or turned.
#include "common/frame_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace alight::common {
namespace {

Eigen::Quaterniond yaw(double rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ()));
}

// A circle flown for `seconds`: the mocap at 100 Hz, the autopilot at 30 Hz, its frame moved by
// `shift` and turned by `turn` about down, 5 ms late, with centimetre noise.
FrameAgreement fly(double seconds, const Eigen::Vector3d& shift, double turn,
                   FrameCheck check = FrameCheck{}) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  const auto at = [](double t) {
    return Eigen::Vector3d(std::cos(0.5 * t), std::sin(0.5 * t), -1.2);
  };
  for (int64_t t = 0; t < static_cast<int64_t>(seconds * 1e9); t += 10'000'000) {
    const double s = t * 1e-9;
    check.mocap(t, at(s), yaw(0.5 * s));
    if (t % 30'000'000 == 0) {
      const double late = s - 0.005;
      const Eigen::Vector3d p =
          yaw(turn) * at(late) + shift + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      check.autopilot(t, p, yaw(turn + 0.5 * late));
    }
  }
  return check.agreement();
}

TEST(FrameCheck, SaysNothingOnTooFewPoses) {
  const auto a = fly(0.3, Eigen::Vector3d::Zero(), 0);
  EXPECT_FALSE(a.known);
  EXPECT_LT(a.pairs, 20u);
  EXPECT_NE(a.text().find("not known yet"), std::string::npos);
}

TEST(FrameCheck, TheSameFlightInBothAgrees) {
  const auto a = fly(5, Eigen::Vector3d::Zero(), 0);
  ASSERT_TRUE(a.known);
  EXPECT_TRUE(a.agree) << a.text();
  EXPECT_LT(a.offset_m.norm(), 0.03);
  EXPECT_LT(std::abs(a.yaw_deg), 1.0);
  // The window keeps the last 2 s: 67 of the autopilot's poses.
  EXPECT_NEAR(static_cast<double>(a.pairs), 67, 2);
}

TEST(FrameCheck, AnOriginElsewhereIsItsOffset) {
  const auto a = fly(5, Eigen::Vector3d(1.3, -0.2, 0), 0);
  ASSERT_TRUE(a.known);
  EXPECT_FALSE(a.agree);
  EXPECT_NEAR(a.offset_m.x(), 1.3, 0.03);
  EXPECT_NEAR(a.offset_m.y(), -0.2, 0.03);
  EXPECT_NE(a.text().find("1.32 m (x +1.30, y -0.20"), std::string::npos) << a.text();
}

TEST(FrameCheck, AFrameTurnedAboutDownIsItsTurn) {
  // A local frame whose x axis is the world's y: turned 90 degrees about down.
  const auto a = fly(5, Eigen::Vector3d::Zero(), M_PI / 2);
  ASSERT_TRUE(a.known);
  EXPECT_FALSE(a.agree);
  EXPECT_NEAR(a.yaw_deg, 90, 1);
}

TEST(FrameCheck, PosesWithNoMocapNearTheirInstantAreNotPaired) {
  // The mocap at 5 Hz (bodies lost and found): each autopilot pose 100 ms from the nearest.
  FrameCheck check;
  for (int64_t t = 0; t < 2'000'000'000; t += 200'000'000)
    check.mocap(t, Eigen::Vector3d::Zero(), yaw(0));
  for (int64_t t = 100'000'000; t < 2'000'000'000; t += 200'000'000)
    check.autopilot(t, Eigen::Vector3d::Zero(), yaw(0));
  EXPECT_EQ(check.agreement().pairs, 0u);
}

}  // namespace
}  // namespace alight::common
