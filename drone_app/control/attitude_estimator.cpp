#include "drone_app/control/attitude_estimator.hpp"

#include <cmath>

#include "common/quaternion.hpp"

namespace alight::drone_app::control {

void AttitudeEstimator::reset(const Eigen::Vector3d& accel, const Eigen::Quaterniond* q_mocap) {
  // At rest the accelerometer reads -g along world z, seen in the body frame: -accel is the
  // world's down in body axes, and the attitude (no yaw) is the arc taking it onto world z.
  q_ = q_mocap ? *q_mocap : common::tilt_of(common::shortest_arc(-accel, Eigen::Vector3d(0, 0, 1)));
  q_.normalize();
  bias_.setZero();
}

void AttitudeEstimator::update(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, const Eigen::Quaterniond* q_mocap,
                               double dt) {
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  // body frame, rad
  const double a = accel.norm();
  if (a > 1e-6 && std::abs(a / p_.gravity - 1) < p_.accel_trust_band) {
    // Gravity's direction in the body frame, measured (accelerometer) against estimated.
    const Eigen::Vector3d down_measured = -accel / a;
    const Eigen::Vector3d down_estimated = q_.conjugate() * Eigen::Vector3d(0, 0, 1);
    error += down_measured.cross(down_estimated);
  }
  if (q_mocap) error += common::rotation_vector(q_.conjugate() * *q_mocap);
  bias_ -= p_.ki * error * dt;
  for (int i = 0; i < 3; ++i) bias_[i] = std::clamp(bias_[i], -p_.max_bias_rad_s, p_.max_bias_rad_s);
  const Eigen::Vector3d w = gyro - bias_ + p_.kp * error;
  q_ = (q_ * common::quat_exp(0.5 * dt * w)).normalized();
}

}  // namespace alight::drone_app::control
