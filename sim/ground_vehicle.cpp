#include "sim/ground_vehicle.hpp"

#include <algorithm>
#include <cmath>

namespace alight::sim {

GroundVehicle::GroundVehicle(const VehicleParams& p) : p_(p) {
  s_.xy = p_.start.head<2>();
  s_.psi = p_.start.z();
  if (const Segment* seg = segment_at(0)) {
    // The paper's vehicle is already driving when the experiment starts.
    s_.speed = seg->speed_mps;
    s_.yaw_rate = seg->yaw_rate_rps;
  }
}

const Segment* GroundVehicle::segment_at(double t) const {
  double end = 0;
  for (const Segment& s : p_.segments) {
    end += s.duration_s;
    if (t + 1e-9 < end) return &s;  // a summed step time may fall a rounding short of a boundary
  }
  return nullptr;
}

void GroundVehicle::step(double dt) {
  const Segment* seg = segment_at(s_.t);
  const double want = seg ? seg->speed_mps : 0.0;
  const double dv = std::clamp(want - s_.speed, -p_.max_accel_mps2 * dt, p_.max_accel_mps2 * dt);
  s_.yaw_rate = seg ? seg->yaw_rate_rps : 0.0;
  // Midpoint: the heading half-way through the step carries the position.
  const double v_mid = s_.speed + dv / 2, psi_mid = s_.psi + s_.yaw_rate * dt / 2;
  s_.xy += dt * v_mid * Eigen::Vector2d(std::cos(psi_mid), std::sin(psi_mid));
  s_.psi = std::remainder(s_.psi + s_.yaw_rate * dt, 2 * M_PI);
  s_.speed += dv;
  s_.t += dt;
  if (p_.bob_amplitude_rad > 0) {
    const double w = 2 * M_PI * p_.bob_frequency_hz * s_.t;
    s_.roll = p_.bob_amplitude_rad * std::sin(w);
    s_.pitch = p_.bob_amplitude_rad * std::sin(0.7 * w + 1.0);
  }
}

bool GroundVehicle::over_plate(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2d d = xy - s_.xy;
  const double c = std::cos(s_.psi), s = std::sin(s_.psi);
  const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  return local.cwiseAbs().maxCoeff() <= p_.plate_half_m;
}

Eigen::Isometry3d GroundVehicle::T_world_target() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const double c = std::cos(s_.psi), s = std::sin(s_.psi);
  T.linear().col(0) = Eigen::Vector3d(c, s, 0);
  T.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  T.linear().col(1) = T.linear().col(2).cross(T.linear().col(0));
  T.translation() = s_.plate_centre(p_.plate_height_m);
  // Only when it rocks, so that a level plate's frame is the one it always was, to the bit.
  if (s_.roll != 0 || s_.pitch != 0) {
    T.linear() = T.linear() * (Eigen::AngleAxisd(s_.roll, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(s_.pitch, Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
  }
  return T;
}

Eigen::Quaterniond GroundVehicle::plate_attitude() const {
  if (s_.roll == 0 && s_.pitch == 0) return s_.attitude();
  // The target frame's z is up, the world's and the vehicle's down: turn it over about x.
  return Eigen::Quaterniond(T_world_target().linear() * Eigen::Vector3d(1, -1, -1).asDiagonal());
}

}  // namespace alight::sim
