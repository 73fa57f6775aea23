#include "drone_app/pose_history.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace alight::drone_app {
namespace {

constexpr int64_t kMs = 1'000'000;

// A pose at t ms: moving along x at 1 m/s, turning about z at 1 rad/s.
hal::PoseSample pose_at_ms(int64_t t_ms) {
  hal::PoseSample p;
  p.time_ns = t_ms * kMs;
  const double t = static_cast<double>(t_ms) * 1e-3;
  p.p_world_body = Eigen::Vector3d(t, 0.5, -1.0);
  p.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()));
  p.v_world_body = Eigen::Vector3d(1, 0, 0);
  p.velocity_valid = true;
  return p;
}

TEST(PoseHistory, GivesThePoseOfAnInstantBetweenTwoAndTheNewestAfterThem) {
  PoseHistory h;
  EXPECT_FALSE(h.at(0, kMaxPoseGapNs)) << "nothing kept yet";
  for (int64_t t = 0; t <= 100; t += 10) h.add(pose_at_ms(t));
  const auto p = h.at(43 * kMs, kMaxPoseGapNs);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->time_ns, 43 * kMs);
  EXPECT_NEAR(p->p_world_body.x(), 0.043, 1e-12);
  EXPECT_NEAR(p->p_world_body.y(), 0.5, 1e-12);
  EXPECT_NEAR(p->q_world_body.angularDistance(pose_at_ms(43).q_world_body), 0, 1e-9);
  EXPECT_TRUE(p->velocity_valid);
  // On a sample, that sample; after the newest, the newest (nothing later has come).
  EXPECT_NEAR(h.at(50 * kMs, kMaxPoseGapNs)->p_world_body.x(), 0.050, 1e-12);
  EXPECT_EQ(h.at(130 * kMs, kMaxPoseGapNs)->time_ns, 100 * kMs);
  EXPECT_FALSE(h.at(-1, kMaxPoseGapNs)) << "before the oldest";
}

TEST(PoseHistory, LeavesOutRepeatsAndOlderPosesAndGivesNoneAcrossADropout) {
  PoseHistory h;
  h.add(pose_at_ms(0));
  h.add(pose_at_ms(10));
  h.add(pose_at_ms(10));  // the loop reading the same newest pose again
  auto stray = pose_at_ms(5);
  stray.p_world_body.x() = 9;
  h.add(stray);
  EXPECT_EQ(h.size(), 2u);
  EXPECT_NEAR(h.at(5 * kMs, kMaxPoseGapNs)->p_world_body.x(), 0.005, 1e-12);
  // The body lost for 300 ms: no pose of the instants in between, poses either side of it.
  h.add(pose_at_ms(310));
  EXPECT_FALSE(h.at(200 * kMs, kMaxPoseGapNs));
  EXPECT_TRUE(h.at(8 * kMs, kMaxPoseGapNs));
  EXPECT_TRUE(h.at(310 * kMs, kMaxPoseGapNs));
}

TEST(PoseHistory, KeepsTheNewestWhenFullAndForgetsTheOldest) {
  PoseHistory h;
  const int64_t n = static_cast<int64_t>(PoseHistory::kCapacity);
  for (int64_t i = 0; i < n + 10; ++i) h.add(pose_at_ms(i));
  EXPECT_EQ(h.size(), PoseHistory::kCapacity);
  EXPECT_FALSE(h.at(9 * kMs, kMaxPoseGapNs)) << "forgotten";
  for (const int64_t t : {int64_t{10}, n, n + 9}) {
    const auto p = h.at(t * kMs + kMs / 2, kMaxPoseGapNs);
    ASSERT_TRUE(p) << t;
    EXPECT_NEAR(p->p_world_body.x(), std::min<double>(t + 0.5, n + 9) * 1e-3, 1e-12) << t;
  }
}

}  // namespace
}  // namespace alight::drone_app
