#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/quaternion.hpp"

namespace alight::common {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

Quaterniond random_quat(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

// Same rotation (q and -q are the same).
::testing::AssertionResult same_rotation(const Quaterniond& a, const Quaterniond& b, double tol = 1e-9) {
  const double d = std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
  if (d < tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "distance " << d << " between " << a.coeffs().transpose()
                                       << " and " << b.coeffs().transpose();
}

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * kPi + 0.1), -kPi + 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.3), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-100, 100);
  for (int i = 0; i < 1000; ++i) {
    const double a = u(rng);
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::remainder(a - w, 2 * kPi), 0.0, 1e-9);
  }
}

TEST(QuatLogExp, ExpOfLogIsIdentityProperty) {
  std::mt19937 rng(2);
  for (int i = 0; i < 2000; ++i) {
    const Quaterniond q = random_quat(rng);
    const Quaterniond back = quat_exp(quat_log(q));
    EXPECT_LT((back.coeffs() - q.coeffs()).norm(), 1e-12) << i;
  }
}

TEST(QuatLogExp, LogOfExpIsIdentityInsidePrincipalBall) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 2000; ++i) {
    Vector3d v(u(rng), u(rng), u(rng));
    if (v.norm() >= kPi / 2) continue;
    EXPECT_LT((quat_log(quat_exp(v)) - v).norm(), 1e-12);
  }
}

TEST(QuatLogExp, NearIdentityAndHalfTurn) {
  EXPECT_LT(quat_log(Quaterniond::Identity()).norm(), 1e-15);
  const Quaterniond tiny(std::cos(1e-10), std::sin(1e-10), 0, 0);
  EXPECT_NEAR(quat_log(tiny).x(), 1e-10, 1e-20);
  // A half turn about z: |log| = pi/2, rotation vector pi about z.
  const Quaterniond half(0, 0, 0, 1);
  EXPECT_NEAR(quat_log(half).z(), kPi / 2, 1e-12);
  EXPECT_NEAR(rotation_vector(half).z(), kPi, 1e-12);
}

TEST(QuatLogExp, RotationVectorTakesTheShortWay) {
  // -q rotates like q; its rotation vector must be the same short one (angle <= pi).
  std::mt19937 rng(4);
  for (int i = 0; i < 500; ++i) {
    const Quaterniond q = random_quat(rng);
    const Quaterniond neg(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_LT((rotation_vector(q) - rotation_vector(neg)).norm(), 1e-9);
    EXPECT_LE(rotation_vector(q).norm(), kPi + 1e-12);
    const Eigen::AngleAxisd aa(q);
    EXPECT_TRUE(same_rotation(Quaterniond(Eigen::AngleAxisd(rotation_vector(q).norm(),
                                                            rotation_vector(q).normalized())),
                              q, 1e-9));
  }
}

TEST(Compose, WithInverseIsIdentity) {
  std::mt19937 rng(5);
  for (int i = 0; i < 500; ++i) {
    const Quaterniond q = random_quat(rng);
    EXPECT_TRUE(same_rotation(q * q.inverse(), Quaterniond::Identity(), 1e-12));
    EXPECT_GE(canonical(q).w(), 0.0);
    EXPECT_TRUE(same_rotation(canonical(q), q));
  }
}

TEST(ShortestArc, MapsFromOntoTo) {
  std::mt19937 rng(6);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 1000; ++i) {
    const Vector3d a(n(rng), n(rng), n(rng));
    const Vector3d b(n(rng), n(rng), n(rng));
    const Quaterniond q = shortest_arc(a, b);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_LT((q * a.normalized() - b.normalized()).norm(), 1e-9);
    // Smallest: the rotation axis is orthogonal to both.
    if (a.cross(b).norm() > 1e-6) {
      EXPECT_NEAR(q.vec().dot(a), 0.0, 1e-9);
    }
  }
}

TEST(ShortestArc, ParallelIsIdentity) {
  const Quaterniond q = shortest_arc(Vector3d(0, 0, -2), Vector3d(0, 0, -1));
  EXPECT_TRUE(same_rotation(q, Quaterniond::Identity()));
}

TEST(ShortestArc, AntiparallelIsAHalfTurnAboutAnOrthogonalAxis) {
  for (const Vector3d& a : {Vector3d(0, 0, 1), Vector3d(1, 0, 0), Vector3d(1, 2, 3), Vector3d(0, -1, 1e-13)}) {
    const Quaterniond q = shortest_arc(a, -a);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_NEAR(q.w(), 0.0, 1e-12);
    EXPECT_NEAR(q.vec().dot(a.normalized()), 0.0, 1e-9);
    EXPECT_LT((q * a.normalized() + a.normalized()).norm(), 1e-9);
  }
}

TEST(Yaw, ExtractionAndComposition) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int i = 0; i < 500; ++i) {
    const double y = u(rng);
    EXPECT_NEAR(wrap_angle(yaw_of(from_yaw(y)) - y), 0.0, 1e-9);
    const Quaterniond q = random_quat(rng);
    // q = yaw * tilt, and the tilt has no yaw.
    EXPECT_TRUE(same_rotation(from_yaw(yaw_of(q)) * tilt_of(q), q, 1e-9));
    EXPECT_NEAR(yaw_of(tilt_of(q)), 0.0, 1e-9);
    const Quaterniond r = with_yaw(q, y);
    EXPECT_NEAR(wrap_angle(yaw_of(r) - y), 0.0, 1e-9);
    EXPECT_TRUE(same_rotation(tilt_of(r), tilt_of(q), 1e-9));
  }
}

TEST(Yaw, PositiveYawTurnsNoseFromForwardToRight) {
  // World z is down, so +90 degrees of yaw takes x (forward) to y (right).
  const Vector3d nose = from_yaw(kPi / 2) * Vector3d::UnitX();
  EXPECT_LT((nose - Vector3d::UnitY()).norm(), 1e-12);
}

}  // namespace
}  // namespace alight::common
