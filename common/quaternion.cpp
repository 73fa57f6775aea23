#include "common/quaternion.hpp"

#include <cmath>
#include <numbers>

namespace alight::common {

double wrap_angle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double r = std::fmod(a, kTwoPi);
  if (r <= -std::numbers::pi) r += kTwoPi;
  if (r > std::numbers::pi) r -= kTwoPi;
  return r;
}

Eigen::Quaterniond canonical(const Eigen::Quaterniond& q) {
  return q.w() < 0 ? Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

Eigen::Vector3d quat_log(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) {
    // Near identity (or its negative) sin(half)/half -> 1, so the vector part is the answer.
    return q.w() >= 0 ? v : Eigen::Vector3d(-v);
  }
  const double half = std::atan2(s, q.w());
  return v * (half / s);
}

Eigen::Quaterniond quat_exp(const Eigen::Vector3d& v) {
  const double half = v.norm();
  if (half < 1e-12) return Eigen::Quaterniond(1.0, v.x(), v.y(), v.z()).normalized();
  const Eigen::Vector3d axis_sin = v * (std::sin(half) / half);
  return Eigen::Quaterniond(std::cos(half), axis_sin.x(), axis_sin.y(), axis_sin.z());
}

Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& q) { return 2.0 * quat_log(canonical(q)); }

Eigen::Quaterniond shortest_arc(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d a = from.normalized();
  const Eigen::Vector3d b = to.normalized();
  const double d = a.dot(b);
  if (d < -1.0 + 1e-12) {
    // Any axis orthogonal to a works; take the one built from a's smallest component so the
    // cross product is well conditioned.
    Eigen::Vector3d other = Eigen::Vector3d::Zero();
    Eigen::Index i;
    a.cwiseAbs().minCoeff(&i);
    other[i] = 1.0;
    const Eigen::Vector3d axis = a.cross(other).normalized();
    return Eigen::Quaterniond(0.0, axis.x(), axis.y(), axis.z());
  }
  // (1 + a.b, a x b) normalised is the half-angle quaternion of the arc.
  const Eigen::Vector3d c = a.cross(b);
  return Eigen::Quaterniond(1.0 + d, c.x(), c.y(), c.z()).normalized();
}

double yaw_of(const Eigen::Quaterniond& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                    1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

Eigen::Quaterniond from_yaw(double yaw) {
  return Eigen::Quaterniond(std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2));
}

Eigen::Quaterniond tilt_of(const Eigen::Quaterniond& q) {
  return (from_yaw(-yaw_of(q)) * q).normalized();
}

Eigen::Quaterniond with_yaw(const Eigen::Quaterniond& q, double yaw) {
  return (from_yaw(yaw) * tilt_of(q)).normalized();
}

}  // namespace alight::common
