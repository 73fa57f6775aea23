// The online stamp offset, on images made from known motion: the drone swaying and turning
// above a platform that drives, each image showing the instant `delta` before its poses'.
#include "ground_station/estimation/stamp_offset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

namespace alight::ground_station::estimation {
namespace {

struct Motion {
  bool drone_moves = true, platform_moves = true;
  Eigen::Vector3d drone_p(double t) const {
    if (!drone_moves) return {0.3, 0, -1.0};
    return {0.3 * t * platform_moves + 0.08 * std::sin(2.1 * t), 0.06 * std::cos(1.3 * t),
            -1.0 + 0.05 * std::sin(0.7 * t)};
  }
  Eigen::Quaterniond drone_q(double t) const {
    if (!drone_moves) return Eigen::Quaterniond::Identity();
    return Eigen::Quaterniond(
        Eigen::AngleAxisd(0.4 * std::sin(0.5 * t), Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(0.06 * std::sin(2.1 * t), Eigen::Vector3d::UnitY()) *
        Eigen::AngleAxisd(0.05 * std::cos(1.7 * t), Eigen::Vector3d::UnitX()));
  }
  Eigen::Vector3d drone_v(double t) const { return (drone_p(t + 1e-4) - drone_p(t - 1e-4)) / 2e-4; }
  Eigen::Vector3d platform_p(double t) const { return {0.3 * t * platform_moves, 0, -0.15}; }
};

// 60 images a second for `seconds`, each showing the instant delta(t) before its stamp, the
// marker 2 cm off the platform body's origin, the camera's measure with 2 mm of noise.
std::vector<StampOffsetEstimator::Warning> fly(StampOffsetEstimator& e, const Motion& m,
                                               double seconds,
                                               const std::function<double(double)>& delta) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.002);
  const Eigen::Vector3d marker_in_platform(0.02, -0.01, 0);
  std::vector<StampOffsetEstimator::Warning> said;
  for (int k = 0; k < static_cast<int>(seconds * 60); ++k) {
    const double t = k / 60.0, shown = t - delta(t);
    // What the camera measured, relative to the drone as it was at the instant shown, put in
    // the world through the drone's pose at the stamp.
    const Eigen::Vector3d in_body =
        m.drone_q(shown).inverse() * (m.platform_p(shown) + marker_in_platform - m.drone_p(shown));
    PairedImage img;
    img.stamp_ns = static_cast<int64_t>(std::llround(t * 1e9));
    img.p_drone = m.drone_p(t);
    img.q_drone = m.drone_q(t);
    img.v_drone = m.drone_v(t);
    img.p_platform = m.platform_p(t);
    img.p_marker =
        img.p_drone + img.q_drone * in_body + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (const auto w = e.update(img); w != StampOffsetEstimator::Warning::kNone) said.push_back(w);
  }
  return said;
}

TEST(StampOffset, TheOffsetOfImagesFromTheirPosesIsFoundAndAnOffOneWarned) {
  for (const double delta : {0.0, 0.004, 0.015, -0.012}) {
    StampOffsetEstimator e;
    const auto said = fly(e, Motion{}, 40, [&](double) { return delta; });
    const auto s = e.settled();
    ASSERT_TRUE(s) << delta;
    EXPECT_NEAR(s->offset_s, delta, 0.001) << delta;
    std::printf("delta %.4f est %.5f sigma %.5f\n", delta, s->offset_s, s->sigma_s);
    EXPECT_LT(s->sigma_s, 0.001);
    const bool off = std::abs(delta) > e.params().warn_offset_s;
    ASSERT_EQ(said.size(), off ? 1u : 0u) << delta;
    if (off) {
      EXPECT_EQ(said.front(), StampOffsetEstimator::Warning::kOff);
    }
  }
}

// The drone's own turn alone (a platform at rest) moves the marker in the image too.
TEST(StampOffset, TheDronesTurnAloneTellsTheOffset) {
  Motion m;
  m.platform_moves = false;
  StampOffsetEstimator e;
  fly(e, m, 40, [](double) { return 0.008; });
  ASSERT_TRUE(e.settled());
  EXPECT_NEAR(e.settled()->offset_s, 0.008, 0.001);
}

// Nothing moving: the residual says nothing of time, and no estimate is shown.
TEST(StampOffset, WithoutMotionNothingIsClaimed) {
  Motion m;
  m.drone_moves = m.platform_moves = false;
  StampOffsetEstimator e;
  fly(e, m, 40, [](double) { return 0.02; });
  EXPECT_FALSE(e.settled());
}

// An offset that changes mid-flight (a camera driver's latency after a reconnect): the estimate
// follows it within some time constants, and says it drifts, once.
TEST(StampOffset, AnOffsetThatMovesIsFollowedAndSaidToDrift) {
  StampOffsetParams p;
  p.time_constant_s = 10;
  StampOffsetEstimator e(p);
  const auto said = fly(e, Motion{}, 100, [](double t) { return t < 40 ? 0.0 : 0.008; });
  ASSERT_TRUE(e.first_settled_s());
  EXPECT_NEAR(*e.first_settled_s(), 0.0, 0.001);
  ASSERT_TRUE(e.settled());
  EXPECT_NEAR(e.settled()->offset_s, 0.008, 0.001);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said.front(), StampOffsetEstimator::Warning::kDrifting);
}

}  // namespace
}  // namespace alight::ground_station::estimation
