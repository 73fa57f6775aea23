#include <gtest/gtest.h>

#include <random>

#include "common/quaternion.hpp"
#include "drone_app/control/attitude_estimator.hpp"

namespace alight::drone_app::control {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

double angle(const Quaterniond& a, const Quaterniond& b) { return 2 * std::acos(std::min(1.0, std::abs(a.dot(b)))); }

// What the IMU of a body at attitude q (not accelerating) reads.
Vector3d accel_at(const Quaterniond& q) { return q.conjugate() * Vector3d(0, 0, -9.81); }

TEST(AttitudeEstimator, ResetTakesTheTiltFromTheAccelerometer) {
  const Quaterniond q = Quaterniond(Eigen::AngleAxisd(0.2, Vector3d::UnitX())) * Quaterniond(Eigen::AngleAxisd(-0.1, Vector3d::UnitY()));
  AttitudeEstimator e;
  e.reset(accel_at(q), nullptr);
  // Same gravity direction, no heading.
  EXPECT_LT((e.attitude().conjugate() * Vector3d(0, 0, 1) - q.conjugate() * Vector3d(0, 0, 1)).norm(), 1e-9);
  EXPECT_NEAR(common::yaw_of(e.attitude()), 0, 1e-9);
}

TEST(AttitudeEstimator, LearnsTheGyroBiasWhileStill) {
  const Vector3d bias(0.02, -0.015, 0.03);
  const Quaterniond q = Quaterniond(Eigen::AngleAxisd(0.1, Vector3d(1, 1, 0).normalized()));
  for (const bool mocap : {false, true}) {
    AttitudeEstimator e;
    e.reset(accel_at(q), mocap ? &q : nullptr);
    std::mt19937 rng(1);
    std::normal_distribution<double> n(0, 1);
    for (int k = 0; k < 200 * 120; ++k) {  // two minutes at 200 Hz
      const Vector3d gyro = bias + 0.003 * Vector3d(n(rng), n(rng), n(rng));
      const Vector3d acc = accel_at(q) + 0.05 * Vector3d(n(rng), n(rng), n(rng));
      e.update(gyro, acc, mocap ? &q : nullptr, 0.005);
    }
    const Vector3d down_err = e.attitude().conjugate() * Vector3d(0, 0, 1) - q.conjugate() * Vector3d(0, 0, 1);
    EXPECT_LT(down_err.norm(), 0.5 * M_PI / 180) << "mocap " << mocap;
    EXPECT_LT((e.gyro_bias().head<2>() - bias.head<2>()).norm(), 0.003) << "mocap " << mocap;
    // The yaw bias is observable only with a heading reference.
    if (mocap) {
      EXPECT_NEAR(e.gyro_bias().z(), bias.z(), 0.003);
      EXPECT_LT(angle(e.attitude(), q), 0.5 * M_PI / 180);
    }
  }
}

TEST(AttitudeEstimator, TracksAManoeuvreWithMocap) {
  AttitudeEstimator e;
  Quaterniond q = Quaterniond::Identity();
  e.reset(accel_at(q), &q);
  const Vector3d bias(0.01, 0.01, -0.02);
  double worst = 0;
  for (int k = 0; k < 200 * 40; ++k) {
    const double t = k * 0.005;
    const Vector3d w(0.8 * std::sin(1.3 * t), 0.6 * std::cos(0.9 * t), 0.5);
    q = (q * common::quat_exp(0.5 * 0.005 * w)).normalized();
    // Mocap at a quarter of the rate; the accelerometer is taken as it comes.
    e.update(w + bias, accel_at(q), k % 4 == 0 ? &q : nullptr, 0.005);
    if (t > 20) worst = std::max(worst, angle(e.attitude(), q));  // once the bias is learnt
  }
  EXPECT_LT(worst, 1.0 * M_PI / 180);
}

TEST(AttitudeEstimator, IgnoresTheAccelerometerDuringHardAcceleration) {
  AttitudeEstimator e;
  const Quaterniond level = Quaterniond::Identity();
  e.reset(accel_at(level), nullptr);
  // 1 g of sideways acceleration: the accelerometer lies about "down"; the estimate must not follow.
  for (int k = 0; k < 200; ++k) e.update(Vector3d::Zero(), accel_at(level) + Vector3d(9.81, 0, 0), nullptr, 0.005);
  EXPECT_LT(angle(e.attitude(), level), 1e-9);
}

}  // namespace
}  // namespace alight::drone_app::control
