#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "drone_app/hal/hal.hpp"
#include "drone_app/platform/ardrone2/navboard_protocol.hpp"

// Raw navboard samples to SI units in the body frame (forward-right-down), and the start-up
// calibration that makes them trustworthy: gyro biases, accelerometer offsets and one scale,
// from a still drone standing level.
namespace alight::drone_app::ardrone2 {

struct ImuScaling {
  double gyro_lsb_per_dps = 16.4;     // MPU-6050 at +-2000 deg/s
  double accel_lsb_per_g = 512.0;
  double accel_neutral = 2048.0;
  // Board axes to body axes, per axis (Paparazzi's AR.Drone 2 airframe: gyro +,-,-; accel -,+,+).
  Eigen::Vector3d gyro_sign{1, -1, -1};
  Eigen::Vector3d accel_sign{-1, 1, 1};
  double gravity = 9.81;
};

struct ImuCalibration {
  Eigen::Vector3d gyro_bias_raw = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_offset_raw = Eigen::Vector3d::Zero();  // around accel_neutral
  double accel_scale = 1.0;  // corrects the nominal LSB/g so that still means 1 g
  int samples = 0;
};

struct CalibrationParams {
  int samples = 400;                 // 2 s at 200 Hz
  double max_gyro_std_dps = 0.5;     // more: the drone was moved, or the motors run
  double max_accel_std_g = 0.02;
  double max_tilt_rad = 0.1;         // the drone must stand level for the offsets to mean 0
  double max_scale_error = 0.1;      // a gravity norm this far from 1 g: a broken sensor
};

// Collects still samples; then finish() gives the calibration or says why there is none.
class ImuCalibrator {
 public:
  ImuCalibrator(ImuScaling scaling, CalibrationParams params) : s_(scaling), p_(params) {}
  void add(const NavFrame& f);
  bool full() const { return n_ >= p_.samples; }
  // Resets the collection either way, so a failed attempt can simply be repeated.
  std::optional<ImuCalibration> finish(std::string& why);

 private:
  ImuScaling s_;
  CalibrationParams p_;
  int n_ = 0;
  Eigen::Vector3d gyro_sum_ = Eigen::Vector3d::Zero(), gyro_sq_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc_sum_ = Eigen::Vector3d::Zero(), acc_sq_ = Eigen::Vector3d::Zero();
};

// One frame in SI units, body frame: rad/s and specific force in m/s^2 (still: 0, 0, -g).
hal::ImuSample to_imu_sample(const NavFrame& f, const ImuScaling& s, const ImuCalibration& c, int64_t time_ns);

}  // namespace alight::drone_app::ardrone2
