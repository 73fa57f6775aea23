#include "drone_app/control/quadrotor_control.hpp"

#include <algorithm>
#include <cmath>

#include "common/quaternion.hpp"

namespace alight::drone_app::control {

Eigen::Vector3d attitude_torque(const Eigen::Quaterniond& q, const Eigen::Quaterniond& q_d,
                                const Eigen::Vector3d& omega, const AttitudeGains& g) {
  const Eigen::Quaterniond q_e = common::canonical(q_d.conjugate() * q);
  return -2.0 * g.k_eta.cwiseProduct(common::quat_log(q_e)) - g.k_omega.cwiseProduct(omega);
}

Eigen::Quaterniond desired_tilt(const Eigen::Vector3d& b, const Eigen::Vector3d& u) {
  const Eigen::Vector3d bn = b.normalized();
  const double n = u.norm();
  if (n < 1e-12) return Eigen::Quaterniond::Identity();
  const Eigen::Vector3d c = bn.cross(u);
  const double w = bn.dot(u) + n;
  if (w < 1e-9 * n) return common::shortest_arc(bn, u);  // antiparallel: the formula vanishes
  return Eigen::Quaterniond(w, c.x(), c.y(), c.z()).normalized();
}

ThrustCommand position_control(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                               const Eigen::Vector3d& p_d, const Eigen::Vector3d& v_d, double psi_d,
                               const PositionGains& g, const Eigen::Vector3d& a_i) {
  ThrustCommand out;
  const Eigen::Vector3d e = p - p_d, de = v - v_d;
  const Eigen::Vector3d up(0, 0, -1);
  // Force in the world frame: the feedback acceleration, and gravity's weight held up.
  Eigen::Vector3d f = g.mass_kg * (-g.kx.cwiseProduct(e) - g.kv.cwiseProduct(de) + a_i) +
                      g.mass_kg * g.gravity * up;
  // Tilt limit: keep the vertical part, shrink the horizontal part to the allowed cone. A
  // force pointing down (a commanded fall faster than gravity) is not followed: the vertical
  // part is held at the minimum thrust, up.
  double vertical = f.dot(up);
  if (vertical < g.min_thrust_n) {
    vertical = g.min_thrust_n;
    out.saturated = true;
  }
  Eigen::Vector3d horizontal = f - f.dot(up) * up;
  const double max_h = vertical * std::tan(g.max_tilt_rad);
  if (horizontal.norm() > max_h) {
    horizontal *= max_h / horizontal.norm();
    out.saturated = true;
  }
  f = vertical * up + horizontal;
  double thrust = f.norm();
  if (thrust > g.max_thrust_n) {
    f *= g.max_thrust_n / thrust;
    thrust = g.max_thrust_n;
    out.saturated = true;
  }
  out.thrust_n = thrust;
  // The rotors push along body -z: rotate it onto f, then turn about that axis to psi_d.
  const Eigen::Quaterniond tilt = desired_tilt(Eigen::Vector3d(0, 0, -1), f);
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(common::wrap_angle(psi_d - common::yaw_of(tilt)),
                                                  Eigen::Vector3d::UnitZ()));
  out.q_d = (tilt * turn).normalized();
  return out;
}

namespace {

// [T tau_x tau_y tau_z] = M f. Positions (x forward, y right): 1 (+a, -a), 2 (+a, +a),
// 3 (-a, +a), 4 (-a, -a) with a = arm / sqrt 2. Thrust is along -z, so a motor at (x, y)
// gives tau_x = -y f and tau_y = x f; rotors 1 and 3 react +yaw, 2 and 4 -yaw.
Eigen::Matrix4d allocation(const MixerParams& p) {
  const double a = p.arm_m / std::sqrt(2.0), k = p.yaw_per_thrust_m;
  Eigen::Matrix4d m;
  m << 1, 1, 1, 1,   //
      a, -a, -a, a,  //
      a, a, -a, -a,  //
      k, -k, k, -k;
  return m;
}

}  // namespace

Mixer::Mixer(const MixerParams& params) : p_(params), M_(allocation(params)), Minv_(M_.inverse()) {}

bool Mixer::fit(double thrust_n, const Eigen::Vector3d& torque, Eigen::Vector4d& motors) const {
  const Eigen::Vector4d d = Minv_ * Eigen::Vector4d(0, torque.x(), torque.y(), torque.z());
  // The collective (per motor) may move within [lo, hi] and keep every motor in range.
  const double lo = p_.min_motor_n - d.minCoeff(), hi = p_.max_motor_n - d.maxCoeff();
  if (lo > hi + 1e-12) return false;
  motors = d + Eigen::Vector4d::Constant(std::clamp(thrust_n / 4, lo, std::max(lo, hi)));
  return true;
}

namespace {

// The largest s in [0, 1] for which ok(s) holds, given that ok(0) does (bisection).
template <class F>
double largest_fraction(F ok) {
  double lo = 0, hi = 1;
  if (ok(1.0)) return 1.0;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

MixerOutput Mixer::mix(double thrust_n, const Eigen::Vector3d& torque) const {
  MixerOutput out;
  Eigen::Vector4d f = Minv_ * Eigen::Vector4d(thrust_n, torque.x(), torque.y(), torque.z());
  const bool in_range =
      f.minCoeff() >= p_.min_motor_n - 1e-12 && f.maxCoeff() <= p_.max_motor_n + 1e-12;
  if (!in_range) {
    out.saturated = true;
    Eigen::Vector4d tmp;
    const Eigen::Vector3d roll_pitch(torque.x(), torque.y(), 0);
    if (!fit(thrust_n, torque, f)) {
      if (fit(thrust_n, roll_pitch, tmp)) {
        // Roll and pitch fit without yaw: keep as much yaw as fits.
        const double s = largest_fraction([&](double k) {
          return fit(thrust_n, roll_pitch + Eigen::Vector3d(0, 0, k * torque.z()), tmp);
        });
        fit(thrust_n, roll_pitch + Eigen::Vector3d(0, 0, s * torque.z()), f);
      } else {
        const double s =
            largest_fraction([&](double k) { return fit(thrust_n, k * roll_pitch, tmp); });
        fit(thrust_n, s * roll_pitch, f);
      }
    }
  }
  for (int i = 0; i < 4; ++i)
    out.motor_n[static_cast<size_t>(i)] = std::clamp(f[i], p_.min_motor_n, p_.max_motor_n);
  out.achieved = M_ * Eigen::Map<const Eigen::Vector4d>(out.motor_n.data());
  return out;
}

}  // namespace alight::drone_app::control
