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
  return T;
}

}  // namespace alight::sim
