#include "sim/quadrotor.hpp"

#include <algorithm>
#include <cmath>

#include "common/quaternion.hpp"

namespace alight::sim {

namespace {

// Motor i sits at (x, y) in the body frame and spins with reaction-torque sign s.
struct MotorPlace {
  double x, y, s;
};
std::array<MotorPlace, 4> motor_places(double arm) {
  const double a = arm / std::sqrt(2.0);
  return {{{a, -a, 1}, {a, a, -1}, {-a, a, 1}, {-a, -a, -1}}};
}

QuadrotorState plus(const QuadrotorState& s, double h, const Eigen::Vector3d& dp, const Eigen::Vector3d& dv,
                    const Eigen::Vector3d& omega, const Eigen::Vector3d& dw, const std::array<double, 4>& dm) {
  QuadrotorState r = s;
  r.p += h * dp;
  r.v += h * dv;
  r.q = (s.q * common::quat_exp(0.5 * h * omega)).normalized();
  r.w += h * dw;
  for (size_t i = 0; i < 4; ++i) r.motor_n[i] += h * dm[i];
  return r;
}

}  // namespace

Quadrotor::Quadrotor(const QuadrotorParams& p, const QuadrotorState& start)
    : p_(p), s_(start), resting_(start.p.z() >= 0) {
  specific_force_ = s_.q.conjugate() * Eigen::Vector3d(0, 0, -p_.gravity);
}

Eigen::Vector3d Quadrotor::force_world(const QuadrotorState& s, const Air& air) const {
  double thrust = 0;
  for (double f : s.motor_n) thrust += f;
  thrust *= air.thrust_gain;
  const Eigen::Vector3d v_body = s.q.conjugate() * (s.v - air.wind);
  const Eigen::Vector3d f_body = Eigen::Vector3d(0, 0, -thrust) - p_.drag.cwiseProduct(v_body);
  return s.q * f_body;
}

Quadrotor::Deriv Quadrotor::derivative(const QuadrotorState& s, const std::array<double, 4>& cmd,
                                       const Air& air) const {
  Deriv d;
  d.dp = s.v;
  d.dv = force_world(s, air) / p_.mass_kg + Eigen::Vector3d(0, 0, p_.gravity);
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  const auto places = motor_places(p_.arm_m);
  for (size_t i = 0; i < 4; ++i) {
    const double f = s.motor_n[i] * air.thrust_gain;
    // r x (0, 0, -f), plus the rotor's reaction about z.
    tau += Eigen::Vector3d(-places[i].y * f, places[i].x * f, places[i].s * p_.yaw_per_thrust_m * f);
    d.dmotor[i] = (cmd[i] - s.motor_n[i]) / p_.motor_tau_s;
  }
  const Eigen::Vector3d Jw = p_.inertia.cwiseProduct(s.w);
  d.dw = (tau - s.w.cross(Jw)).cwiseQuotient(p_.inertia);
  d.omega = s.w;
  return d;
}

ContactEvent Quadrotor::step(const std::array<double, 4>& command_n, double dt,
                             const Surface& below, const Air& air) {
  std::array<double, 4> cmd;
  for (size_t i = 0; i < 4; ++i) cmd[i] = std::clamp(command_n[i], 0.0, p_.max_motor_n);
  ContactEvent ev;
  if (resting_) {
    // On a surface: carried by it until the thrust lifts the drone off.
    if (force_world(s_, air).z() + p_.mass_kg * p_.gravity < 0) {
      resting_ = false;
    } else {
      for (size_t i = 0; i < 4; ++i) s_.motor_n[i] += dt * (cmd[i] - s_.motor_n[i]) / p_.motor_tau_s;
      s_.p += dt * below.v;
      s_.p.z() = below.z;
      s_.v = below.v;
      s_.w = Eigen::Vector3d(0, 0, below.yaw_rate);
      s_.q = common::from_yaw(common::yaw_of(s_.q) + below.yaw_rate * dt);
      specific_force_ = s_.q.conjugate() * Eigen::Vector3d(0, 0, -p_.gravity);
      return ev;
    }
  }
  const Deriv k1 = derivative(s_, cmd, air);
  const Deriv k2 = derivative(plus(s_, dt / 2, k1.dp, k1.dv, k1.omega, k1.dw, k1.dmotor), cmd, air);
  const Deriv k3 = derivative(plus(s_, dt / 2, k2.dp, k2.dv, k2.omega, k2.dw, k2.dmotor), cmd, air);
  const Deriv k4 = derivative(plus(s_, dt, k3.dp, k3.dv, k3.omega, k3.dw, k3.dmotor), cmd, air);
  std::array<double, 4> dm;
  for (size_t i = 0; i < 4; ++i) dm[i] = (k1.dmotor[i] + 2 * k2.dmotor[i] + 2 * k3.dmotor[i] + k4.dmotor[i]) / 6;
  s_ = plus(s_, dt, (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp) / 6, (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv) / 6,
            (k1.omega + 2 * k2.omega + 2 * k3.omega + k4.omega) / 6, (k1.dw + 2 * k2.dw + 2 * k3.dw + k4.dw) / 6, dm);
  specific_force_ = s_.q.conjugate() * (force_world(s_, air) / p_.mass_kg);
  if (s_.p.z() >= below.z) {
    ev.touched_down = true;
    ev.on_platform = below.platform;
    ev.velocity = s_.v - below.v;
    resting_ = true;
    s_.p.z() = below.z;
    s_.v = below.v;
    s_.w = Eigen::Vector3d(0, 0, below.yaw_rate);
    s_.q = common::from_yaw(common::yaw_of(s_.q));
    specific_force_ = s_.q.conjugate() * Eigen::Vector3d(0, 0, -p_.gravity);
  }
  return ev;
}

ImuModel::ImuModel(const ImuParams& p, uint32_t seed) : p_(p), rng_(seed) {
  gyro_bias_ = gauss3(p_.gyro_bias_rad_s);
  accel_bias_ = gauss3(p_.accel_bias_mps2);
}

Eigen::Vector3d ImuModel::gauss3(double sigma) {
  const double a = n_(rng_), b = n_(rng_), c = n_(rng_);
  return sigma * Eigen::Vector3d(a, b, c);
}

void ImuModel::sample(const Eigen::Vector3d& w, const Eigen::Vector3d& f, double dt, Eigen::Vector3d& gyro,
                      Eigen::Vector3d& accel) {
  const double sq = std::sqrt(std::max(dt, 0.0));
  gyro_bias_ += gauss3(p_.gyro_bias_walk * sq);
  accel_bias_ += gauss3(p_.accel_bias_walk * sq);
  gyro = w + gyro_bias_ + gauss3(p_.gyro_noise_rad_s);
  accel = f + accel_bias_ + gauss3(p_.accel_noise_mps2);
}

}  // namespace alight::sim
