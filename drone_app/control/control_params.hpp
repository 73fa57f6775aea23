#pragma once

#include "common/params.hpp"
#include "drone_app/control/attitude_estimator.hpp"
#include "drone_app/control/quadrotor_control.hpp"

namespace alight::drone_app::control {

// The "control" section of config/drone_*.yaml: every gain, limit and physical constant of the
// loop, declared once and validated at load; the algorithms receive the plain structs.
struct ControlConfig {
  double loop_rate_hz = 200;
  PositionGains position;
  AttitudeGains attitude;
  MixerParams mixer;
  AttitudeEstimatorParams estimator;
  bool attitude_from_mocap = false;  // use the mocap attitude directly instead of the estimate
};

// Flattened for the parameter table (its members must be direct ones).
struct ControlParamsFlat {
  double loop_rate_hz;
  double mass_kg, gravity, max_tilt_rad, min_thrust_n, max_thrust_n;
  Eigen::Vector3d kx, kv, k_eta, k_omega;
  double arm_m, yaw_per_thrust_m, min_motor_n, max_motor_n;
  double est_kp, est_ki, est_max_bias_rad_s;
  bool attitude_from_mocap;
};

const common::ParamTable<ControlParamsFlat>& control_param_table();
ControlConfig to_config(const ControlParamsFlat& f);

}  // namespace alight::drone_app::control
