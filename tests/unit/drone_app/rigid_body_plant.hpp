#pragma once

#include <Eigen/Geometry>
#include <array>
#include <limits>

#include "common/quaternion.hpp"

// A rigid quadrotor for the control tests: J w' = tau - w x J w and m a = R (0, 0, -T) + m g
// e_z, semi-implicit Euler at 1 kHz. Surfaces are off unless set: a level platform (top at
// platform_z, half-width platform_half_m around platform_xy) and the floor (floor_z); coming
// down on one, the body rests on it.
namespace alight::drone_app::testing {

struct Plant {
  Eigen::Matrix3d J = Eigen::Vector3d(2.24e-3, 2.99e-3, 4.80e-3).asDiagonal();
  double m = 0.42, g = 9.81;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  bool contact = false;
  Eigen::Vector2d platform_xy = Eigen::Vector2d::Zero();
  double platform_z = std::numeric_limits<double>::infinity(), platform_half_m = 0.25;
  double floor_z = std::numeric_limits<double>::infinity();
  Eigen::Vector3d specific_force = Eigen::Vector3d(0, 0, -9.81);  // what an accelerometer reads, body frame
  Eigen::Vector3d push =
      Eigen::Vector3d::Zero();  // a steady outside acceleration in the air (a draught), world

  void step(double thrust, const Eigen::Vector3d& tau, double dt) {
    w += dt * J.inverse() * (tau - w.cross(J * w));
    q = (q * common::quat_exp(0.5 * dt * w)).normalized();
    const Eigen::Vector3d thrust_world = q * Eigen::Vector3d(0, 0, -thrust) / m;
    v +=
        dt * (thrust_world + Eigen::Vector3d(0, 0, g) + (contact ? Eigen::Vector3d::Zero() : push));
    p += dt * v;
    const bool over_platform = (p.head<2>() - platform_xy).cwiseAbs().maxCoeff() < platform_half_m;
    const double ground = over_platform ? std::min(platform_z, floor_z) : floor_z;
    contact = p.z() >= ground;
    if (contact) {
      // Resting: the surface holds it up, levels it and stops it.
      p.z() = ground;
      v.setZero();
      w.setZero();
      q = common::from_yaw(common::yaw_of(q));
    }
    specific_force = q.conjugate() * (contact ? Eigen::Vector3d(0, 0, -g) : thrust_world);
  }

  void step_motors(const std::array<double, 4>& f, double arm, double k, double dt) {
    const double a = arm / std::sqrt(2.0);
    const double T = f[0] + f[1] + f[2] + f[3];
    const Eigen::Vector3d tau(a * (f[0] - f[1] - f[2] + f[3]), a * (f[0] + f[1] - f[2] - f[3]), k * (f[0] - f[1] + f[2] - f[3]));
    step(T, tau, dt);
  }
};

}  // namespace alight::drone_app::testing
