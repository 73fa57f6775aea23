#pragma once

#include <Eigen/Core>
#include <string>

#include "common/params.hpp"
#include "drone_app/platform/ardrone2/motor_board.hpp"
#include "drone_app/platform/ardrone2/navboard.hpp"
#include "drone_app/platform/ardrone2/twl4030_battery.hpp"
#include "drone_app/platform/v4l2/v4l2_camera.hpp"

namespace alight::drone_app::ardrone2 {

// Section `ardrone2`, flat as the file has it; to_config splits it per device.
struct Ardrone2ParamsFlat {
  std::string gpio_device = "/dev/gpio";
  std::string navboard_device = "/dev/ttyO1";
  std::string motor_device = "/dev/ttyO0";
  std::string camera_device = "/dev/video2";
  std::string i2c_device = "/dev/i2c-1";
  bool motor_select_active_high = false;
  int motor_min_spin_pwm = 20;
  double command_timeout_s = 0.05;
  int calibration_samples = 400;
  double calibration_timeout_s = 10;
  double calibration_max_gyro_std_dps = 0.5;
  double calibration_max_accel_std_g = 0.02;
  double calibration_max_tilt_rad = 0.1;
  double gyro_lsb_per_dps = 16.4;
  double accel_lsb_per_g = 512;
  Eigen::Vector3d gyro_sign{1, -1, -1};
  Eigen::Vector3d accel_sign{-1, 1, 1};
  double battery_empty_v = 9.6;
  double battery_full_v = 12.4;
};

struct Ardrone2Config {
  std::string gpio_device;
  NavboardParams navboard;
  MotorBoardParams motors;
  v4l2::V4l2CameraParams camera;
  BatteryParams battery;
};

const common::ParamTable<Ardrone2ParamsFlat>& ardrone2_param_table();
// max_motor_n is the control configuration's: the thrust curve's top is the mixer's.
Ardrone2Config to_config(const Ardrone2ParamsFlat& f, double max_motor_n);

}  // namespace alight::drone_app::ardrone2
