#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace alight::drone_app::control {

struct AttitudeEstimatorParams {
  double kp = 1.5;   // 1/s: how fast the accelerometer (and mocap) pull the estimate
  double ki = 0.2;   // 1/s^2: how fast the gyro bias is learnt (time constant about kp / ki)
  double max_bias_rad_s = 0.2;
  double accel_trust_band = 0.15;  // the accelerometer is used while | |a| / g - 1 | is within this
  double gravity = 9.81;
};

// A Mahony complementary filter with gyro-bias estimation: the gyro propagates the attitude,
// the accelerometer's gravity direction corrects roll and pitch (while the drone is not
// accelerating hard), and, when given, the mocap attitude corrects all three axes. Pure: the
// caller passes dt.
class AttitudeEstimator {
 public:
  explicit AttitudeEstimator(const AttitudeEstimatorParams& p = {}) : p_(p) {}

  // gyro: body rates (rad/s); accel: specific force in the body frame (m/s^2; about (0, 0, -g)
  // at rest, z down); q_mocap: the mocap attitude if fresh. dt in seconds.
  void update(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, const Eigen::Quaterniond* q_mocap, double dt);

  // Starts from the accelerometer's roll and pitch (the drone still), heading from mocap or 0.
  void reset(const Eigen::Vector3d& accel, const Eigen::Quaterniond* q_mocap);

  const Eigen::Quaterniond& attitude() const { return q_; }
  const Eigen::Vector3d& gyro_bias() const { return bias_; }
  Eigen::Vector3d rate(const Eigen::Vector3d& gyro) const { return gyro - bias_; }

 private:
  AttitudeEstimatorParams p_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
};

}  // namespace alight::drone_app::control
