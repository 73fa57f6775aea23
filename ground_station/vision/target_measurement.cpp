#include "ground_station/vision/target_measurement.hpp"

#include <cmath>

namespace alight::ground_station::vision {

TargetMeasurement target_in_world(const Eigen::Isometry3d& T_world_body, const common::CameraExtrinsics& camera,
                                  const Eigen::Isometry3d& T_cam_target) {
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
  T_body_cam.linear() = camera.q_body_cam.toRotationMatrix();
  T_body_cam.translation() = camera.t_body_cam;
  const Eigen::Isometry3d T_world_target = T_world_body * T_body_cam * T_cam_target;
  TargetMeasurement m;
  m.p_world = T_world_target.translation();
  const Eigen::Vector3d x = T_world_target.linear().col(0);
  m.heading_rad = std::atan2(x.y(), x.x());
  return m;
}

Eigen::Vector3d level_up_in_camera(const Eigen::Quaterniond& q_world_body, const common::CameraExtrinsics& camera) {
  return (q_world_body * camera.q_body_cam).conjugate() * Eigen::Vector3d(0, 0, -1);
}

}  // namespace alight::ground_station::vision
