#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "common/params.hpp"

namespace alight::ground_station::vision {

// The target in the world frame, from one marker pose (DESIGN section 4): the position chains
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

// The "camera" section of ground_station's configuration.
struct CameraConfig {
  std::string calibration = "camera_ardrone2_bottom.yaml";  // relative paths are under config/
  std::string layout = "marker_earuco.yaml";
  std::vector<double> q_body_cam = {0.7071067811865476, 0, 0, 0.7071067811865476};  // w x y z
  std::vector<double> t_body_cam = {0, 0, 0.02};  // m, camera centre in the body frame
};
const common::ParamTable<CameraConfig>& camera_param_table();
common::CameraExtrinsics extrinsics(const CameraConfig& c);
std::string config_path(const std::string& file);  // relative to ALIGHT_CONFIG_DIR unless absolute

}  // namespace alight::ground_station::vision
