#include "sim/lab_errors.hpp"

#include <algorithm>
#include <cmath>

namespace alight::sim {

bool CameraErrors::any() const {
  bool lens = false;
  for (double d : distortion) lens = lens || d != 0;
  return focal_scale != 0 || !principal_point_px.isZero() || lens || !mount_rotation_rad.isZero() ||
         !mount_offset_m.isZero();
}

common::CameraModel true_camera(const common::CameraModel& nominal, const CameraErrors& e) {
  common::CameraModel c = nominal;
  c.fx *= 1 + e.focal_scale;
  c.fy *= 1 + e.focal_scale;
  c.cx += e.principal_point_px.x();
  c.cy += e.principal_point_px.y();
  for (size_t i = 0; i < c.dist.size(); ++i) c.dist[i] += e.distortion[i];
  return c;
}

Eigen::Matrix3d rotation_from_angles(const Eigen::Vector3d& a) {
  return (Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

common::CameraExtrinsics true_mount(const common::CameraExtrinsics& nominal,
                                    const CameraErrors& e) {
  common::CameraExtrinsics m = nominal;
  m.q_body_cam = Eigen::Quaterniond(rotation_from_angles(e.mount_rotation_rad) *
                                    nominal.q_body_cam.toRotationMatrix());
  m.t_body_cam = nominal.t_body_cam + e.mount_offset_m;
  return m;
}

Eigen::Isometry3d PivotOffset::transform() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_angles(rotation_rad);
  T.translation() = offset_m;
  return T;
}

OrderedDelay::OrderedDelay(double latency_s, double jitter_s, uint32_t seed)
    : latency_s_(latency_s), jitter_s_(jitter_s), rng_(seed) {}

double OrderedDelay::due(double t_s) {
  const double latency =
      jitter_s_ > 0 ? std::max(0.0, latency_s_ + jitter_s_ * unit_(rng_)) : latency_s_;
  last_due_s_ = std::max(last_due_s_, t_s + latency);
  return last_due_s_;
}

DelayDistribution::DelayDistribution(double median_s, double p99_s)
    // 2.3263: the standard normal's 99th percentile.
    : median_s_(median_s),
      sigma_(p99_s > median_s && median_s > 0 ? std::log(p99_s / median_s) / 2.3263 : 0) {}

double DelayDistribution::draw(std::mt19937& rng) {
  if (sigma_ == 0) return median_s_;
  return median_s_ * std::exp(sigma_ * unit_(rng));
}

}  // namespace alight::sim
