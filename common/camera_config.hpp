#pragma once

#include <string>
#include <vector>

#include "common/camera_model.hpp"
#include "common/params.hpp"

namespace alight::common {

// The "camera" section: which calibration and marker layout files, and how the camera is
// mounted. The ground station reads it to measure; the simulator reads the same keys from a
// scenario to build the true camera.
struct CameraConfig {
  std::string calibration = "camera_ardrone2_bottom.yaml";  // relative paths are under config/
  std::string layout = "marker_earuco.yaml";
  std::vector<double> q_body_cam = {0.7071067811865476, 0, 0, 0.7071067811865476};  // w x y z
  std::vector<double> t_body_cam = {0, 0, 0.02};  // m, camera centre in the body frame
};
const ParamTable<CameraConfig>& camera_param_table();
CameraExtrinsics extrinsics(const CameraConfig& c);
// A configuration file's path as given: absolute, or relative to the working directory when
// such a file is there, else to config_dir().
std::string config_path(const std::string& file);

}  // namespace alight::common
