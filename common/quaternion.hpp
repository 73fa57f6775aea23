#pragma once

#include <Eigen/Geometry>

// Quaternion helpers on Eigen: Hamilton convention, unit norm, rotating body
// to world. Yaw is the first angle of the Z-Y-X (yaw-pitch-roll) sequence about the world's z
// axis, which points down, so positive yaw turns the nose from x (forward) towards y (right).
namespace alight::common {

// Degrees to radians: configuration keys and printed figures are in degrees.
inline constexpr double kRadPerDeg = 3.14159265358979323846 / 180;

// Wraps an angle (rad) to (-pi, pi].
double wrap_angle(double a);

// The same rotation with a non-negative scalar part: q and -q rotate alike; this one is the
// short way round.
Eigen::Quaterniond canonical(const Eigen::Quaterniond& q);

// Quaternion logarithm of a unit quaternion: the vector part of ln(q) = (0, (theta/2) n), where q
// rotates by theta about the unit axis n. Defined for every unit q; |result| <= pi/2 for a
// canonical q.
Eigen::Vector3d quat_log(const Eigen::Quaterniond& q);

// Inverse of quat_log: exp((0, v)) = (cos|v|, sin|v| v/|v|).
Eigen::Quaterniond quat_exp(const Eigen::Vector3d& v);

// The rotation vector theta * n of q (twice quat_log), taken the short way round.
Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& q);

// The smallest rotation taking direction `from` onto direction `to` (neither need be unit; both
// must be non-zero). Antiparallel vectors give a half turn about an axis orthogonal to `from`.
Eigen::Quaterniond shortest_arc(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

// Yaw (rad, in (-pi, pi]) of q's Z-Y-X decomposition.
double yaw_of(const Eigen::Quaterniond& q);

// A rotation of `yaw` rad about the world z axis.
Eigen::Quaterniond from_yaw(double yaw);

// q with its yaw removed: the tilt part, so that q == from_yaw(yaw_of(q)) * tilt_of(q).
Eigen::Quaterniond tilt_of(const Eigen::Quaterniond& q);

// The attitude with q's tilt and the given yaw.
Eigen::Quaterniond with_yaw(const Eigen::Quaterniond& q, double yaw);

}  // namespace alight::common
