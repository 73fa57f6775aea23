#include "drone_app/control/control_params.hpp"

namespace alight::drone_app::control {

const common::ParamTable<ControlParamsFlat>& control_param_table() {
  static const auto table = [] {
    using F = ControlParamsFlat;
    const PositionGains pg;
    const AttitudeGains ag;
    const MixerParams mp;
    const AttitudeEstimatorParams ep;
    common::ParamTable<F> t("control");
    t.add("loop_rate_hz", &F::loop_rate_hz, 200.0, "Hz", "control loop rate", {50.0, 2000.0})
        .add("mass_kg", &F::mass_kg, pg.mass_kg, "kg", "take-off mass", {0.05, 20.0})
        .add("gravity", &F::gravity, pg.gravity, "m/s^2", "local gravity", {9.7, 9.9})
        .add("max_tilt_rad", &F::max_tilt_rad, pg.max_tilt_rad, "rad", "tilt limit of the position loop", {0.05, 0.8})
        .add("min_thrust_n", &F::min_thrust_n, pg.min_thrust_n, "N", "least collective thrust in flight", {0.0, 50.0})
        .add("max_thrust_n", &F::max_thrust_n, pg.max_thrust_n, "N", "most collective thrust", {0.1, 200.0})
        .add("kx", &F::kx, pg.kx, "1/s^2", "position gains (x y z)", {0.0, 100.0})
        .add("kv", &F::kv, pg.kv, "1/s", "velocity gains (x y z)", {0.0, 100.0})
        .add("k_eta", &F::k_eta, ag.k_eta, "N m/rad", "attitude gains (roll pitch yaw)", {0.0, 20.0})
        .add("k_omega", &F::k_omega, ag.k_omega, "N m s/rad", "rate damping (roll pitch yaw)", {0.0, 5.0})
        .add("arm_m", &F::arm_m, mp.arm_m, "m", "centre to motor", {0.02, 2.0})
        .add("yaw_per_thrust_m", &F::yaw_per_thrust_m, mp.yaw_per_thrust_m, "m", "rotor reaction torque per newton",
             {1e-5, 0.2})
        .add("min_motor_n", &F::min_motor_n, mp.min_motor_n, "N", "least thrust of a spinning motor", {0.0, 50.0})
        .add("max_motor_n", &F::max_motor_n, mp.max_motor_n, "N", "most thrust of a motor", {0.01, 100.0})
        .add("estimator_kp", &F::est_kp, ep.kp, "1/s", "attitude estimator: correction gain", {0.0, 20.0})
        .add("estimator_ki", &F::est_ki, ep.ki, "1/s^2", "attitude estimator: gyro-bias gain", {0.0, 5.0})
        .add("estimator_max_bias", &F::est_max_bias_rad_s, ep.max_bias_rad_s, "rad/s", "gyro-bias limit", {0.0, 2.0})
        .add("attitude_from_mocap", &F::attitude_from_mocap, false, "", "fly on the mocap attitude instead of the estimate");
    t.require("max_thrust_n", [](const F& f) { return f.max_thrust_n > f.mass_kg * f.gravity; },
              "more than the weight (mass_kg * gravity), or the drone cannot hover")
        .require("max_motor_n", [](const F& f) { return f.max_motor_n > f.min_motor_n && 4 * f.max_motor_n >= f.max_thrust_n; },
                 "max_motor_n > min_motor_n and 4 * max_motor_n >= max_thrust_n");
    return t;
  }();
  return table;
}

ControlConfig to_config(const ControlParamsFlat& f) {
  ControlConfig c;
  c.loop_rate_hz = f.loop_rate_hz;
  c.position = {f.kx, f.kv, f.mass_kg, f.gravity, f.max_tilt_rad, f.min_thrust_n, f.max_thrust_n};
  c.attitude = {f.k_eta, f.k_omega};
  c.mixer = {f.arm_m, f.yaw_per_thrust_m, f.min_motor_n, f.max_motor_n};
  c.estimator.kp = f.est_kp;
  c.estimator.ki = f.est_ki;
  c.estimator.max_bias_rad_s = f.est_max_bias_rad_s;
  c.estimator.gravity = f.gravity;
  c.attitude_from_mocap = f.attitude_from_mocap;
  return c;
}

}  // namespace alight::drone_app::control
