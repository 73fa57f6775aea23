#pragma once

#include <Eigen/Geometry>
#include <array>
#include <random>

#include "common/camera_model.hpp"

// The errors of a real lab that a scenario puts between the truth and what the drone and the
// ground station are told: a camera that is not quite its calibration file nor mounted quite
// as the configuration says, motion-capture rigid bodies whose origins are not the bodies'
// own, and delays that vary. Pure: each maps the nominal value (what the binaries' files say)
// to the true one, or draws from a seeded generator. All zero by default, which is the ideal
// world of the other scenarios.
namespace alight::sim {

// The true camera against the nominal one.
struct CameraErrors {
  double focal_scale = 0;  // fraction: fx and fy are (1 + it) times the file's
  Eigen::Vector2d principal_point_px = Eigen::Vector2d::Zero();  // added to (cx, cy)
  std::array<double, 5> distortion{};                            // added to (k1, k2, p1, p2, k3)
  // The mount: the true camera frame is the nominal one turned by these roll, pitch and yaw
  // angles (rotation_from_angles) in the body frame, its centre moved by the offset.
  Eigen::Vector3d mount_rotation_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d mount_offset_m = Eigen::Vector3d::Zero();
  bool any() const;
};

common::CameraModel true_camera(const common::CameraModel& nominal, const CameraErrors& e);
common::CameraExtrinsics true_mount(const common::CameraExtrinsics& nominal, const CameraErrors& e);

// A mocap rigid body whose origin is not the body's: Motive or Vicon place it where the user
// clicked when defining it. Its pose is the body's pose composed with this: roll, pitch and
// yaw angles (rotation_from_angles) and an offset, in the body's frame.
struct PivotOffset {
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  Eigen::Isometry3d transform() const;
};

// Roll, pitch and yaw in the aerospace order: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotation_from_angles(const Eigen::Vector3d& roll_pitch_yaw_rad);

// A stream's delivery times: each item taken at t arrives latency later, scattered by a normal
// jitter (never below zero), and never before the item ahead of it, as a stream arrives in
// order. No draw without a jitter.
class OrderedDelay {
 public:
  OrderedDelay(double latency_s, double jitter_s, uint32_t seed);
  double due(double t_s);

 private:
  double latency_s_, jitter_s_;
  std::mt19937 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  double last_due_s_ = -1e300;
};

// A delay drawn from a log-normal distribution of the given median and 99th percentile, the
// shape of a Wi-Fi link's round trips: most near the median, a long tail. A p99 at or below
// the median gives the median every time.
class DelayDistribution {
 public:
  DelayDistribution(double median_s, double p99_s);
  double draw(std::mt19937& rng);
  double median_s() const { return median_s_; }

 private:
  double median_s_;
  double sigma_;  // of the logarithm
  std::normal_distribution<double> unit_{0.0, 1.0};
};

}  // namespace alight::sim
