#include "drone_app/platform/ardrone2/ardrone2_params.hpp"

#include <cmath>

namespace alight::drone_app::ardrone2 {
namespace {

bool unit_signs(const Eigen::Vector3d& s) {
  return (s.array().abs() == 1.0).all();
}

}  // namespace

const common::ParamTable<Ardrone2ParamsFlat>& ardrone2_param_table() {
  static const auto table = [] {
    using F = Ardrone2ParamsFlat;
    const F d;
    common::ParamTable<F> t("ardrone2");
    t.add("gpio_device", &F::gpio_device, d.gpio_device, "", "Parrot's GPIO driver")
        .add("navboard_device", &F::navboard_device, d.navboard_device, "", "the navigation board's serial port")
        .add("motor_device", &F::motor_device, d.motor_device, "", "the motor controllers' serial port")
        .add("camera_device", &F::camera_device, d.camera_device, "", "the bottom camera (V4L2, 320x240 UYVY)")
        .add("i2c_device", &F::i2c_device, d.i2c_device, "", "the I2C bus of the TWL4030 (battery voltage)")
        .add("motor_select_active_high", &F::motor_select_active_high, d.motor_select_active_high, "",
             "a motor's select line (GPIO 171-174) is high when selected; sources disagree, see docs/lab-guide.md")
        .add("motor_min_spin_pwm", &F::motor_min_spin_pwm, d.motor_min_spin_pwm, "", "least PWM of a spinning motor",
             {0, 200})
        .add("command_timeout_s", &F::command_timeout_s, d.command_timeout_s, "s",
             "armed and no motor command this long: the watchdog stops the motors", {0.01, 1.0})
        .add("calibration_samples", &F::calibration_samples, d.calibration_samples, "",
             "still IMU samples averaged at start-up (200 per second)", {50, 4000})
        .add("calibration_timeout_s", &F::calibration_timeout_s, d.calibration_timeout_s, "s",
             "give up calibrating after this long", {1.0, 120.0})
        .add("calibration_max_gyro_std_dps", &F::calibration_max_gyro_std_dps, d.calibration_max_gyro_std_dps, "deg/s",
             "more gyro noise than this: the drone is moving", {0.01, 20.0})
        .add("calibration_max_accel_std_g", &F::calibration_max_accel_std_g, d.calibration_max_accel_std_g, "g",
             "more accelerometer noise than this: the drone is moving", {0.001, 1.0})
        .add("calibration_max_tilt_rad", &F::calibration_max_tilt_rad, d.calibration_max_tilt_rad, "rad",
             "the drone must stand this level to calibrate", {0.01, 0.5})
        .add("gyro_lsb_per_dps", &F::gyro_lsb_per_dps, d.gyro_lsb_per_dps, "LSB/(deg/s)", "gyro sensitivity",
             {1.0, 1000.0})
        .add("accel_lsb_per_g", &F::accel_lsb_per_g, d.accel_lsb_per_g, "LSB/g", "accelerometer sensitivity",
             {10.0, 10000.0})
        .add("gyro_sign", &F::gyro_sign, d.gyro_sign, "", "board gyro axes to body axes (+1 or -1 each)")
        .add("accel_sign", &F::accel_sign, d.accel_sign, "", "board accelerometer axes to body axes (+1 or -1 each)")
        .add("battery_empty_v", &F::battery_empty_v, d.battery_empty_v, "V", "battery at 0 %", {5.0, 20.0})
        .add("battery_full_v", &F::battery_full_v, d.battery_full_v, "V", "battery at 100 %", {5.0, 20.0});
    t.require("gyro_sign", [](const F& f) { return unit_signs(f.gyro_sign); }, "each sign +1 or -1");
    t.require("accel_sign", [](const F& f) { return unit_signs(f.accel_sign); }, "each sign +1 or -1");
    t.require("battery_full_v", [](const F& f) { return f.battery_full_v > f.battery_empty_v; },
              "more than battery_empty_v");
    return t;
  }();
  return table;
}

Ardrone2Config to_config(const Ardrone2ParamsFlat& f, double max_motor_n) {
  Ardrone2Config c;
  c.gpio_device = f.gpio_device;
  c.navboard.device = f.navboard_device;
  c.navboard.scaling.gyro_lsb_per_dps = f.gyro_lsb_per_dps;
  c.navboard.scaling.accel_lsb_per_g = f.accel_lsb_per_g;
  c.navboard.scaling.gyro_sign = f.gyro_sign;
  c.navboard.scaling.accel_sign = f.accel_sign;
  c.navboard.calibration.samples = f.calibration_samples;
  c.navboard.calibration.max_gyro_std_dps = f.calibration_max_gyro_std_dps;
  c.navboard.calibration.max_accel_std_g = f.calibration_max_accel_std_g;
  c.navboard.calibration.max_tilt_rad = f.calibration_max_tilt_rad;
  c.navboard.calibration_timeout_s = f.calibration_timeout_s;
  c.motors.device = f.motor_device;
  c.motors.select_active_high = f.motor_select_active_high;
  c.motors.curve.max_thrust_n = max_motor_n;
  c.motors.curve.min_spin_pwm = static_cast<uint16_t>(f.motor_min_spin_pwm);
  c.motors.safety.command_timeout_s = f.command_timeout_s;
  c.camera.device = f.camera_device;
  c.battery.device = f.i2c_device;
  c.battery.empty_v = f.battery_empty_v;
  c.battery.full_v = f.battery_full_v;
  return c;
}

}  // namespace alight::drone_app::ardrone2
