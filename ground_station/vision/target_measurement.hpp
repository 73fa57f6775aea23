#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "common/camera_config.hpp"

namespace alight::ground_station::vision {

// The target in the world frame, from one marker pose: the position chains
// the drone's pose at capture, the camera's mounting and PnP's translation; the heading alone
// comes from the marker's rotation, its tilt being poor (1 to 20 degrees from one marker).
struct TargetMeasurement {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  // m
  double heading_rad = 0;  // yaw of the target's x axis (right on the printed page) in the world
};

TargetMeasurement target_in_world(const Eigen::Isometry3d& T_world_body, const common::CameraExtrinsics& camera,
                                  const Eigen::Isometry3d& T_cam_target);

// The plate's up direction (target +z, world -z for a level plate) in the camera frame, from
// the drone's attitude: the level prior of the pose solver.
Eigen::Vector3d level_up_in_camera(const Eigen::Quaterniond& q_world_body, const common::CameraExtrinsics& camera);


}  // namespace alight::ground_station::vision
