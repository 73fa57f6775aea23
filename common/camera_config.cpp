#include "common/camera_config.hpp"

#include <cmath>
#include <filesystem>

#include "common/shipped_files.hpp"

namespace alight::common {

const ParamTable<CameraConfig>& camera_param_table() {
  static const auto table = [] {
    ParamTable<CameraConfig> t("camera");
    t.add("calibration", &CameraConfig::calibration, std::string("camera_ardrone2_bottom.yaml"), "",
          "camera calibration in OpenCV's YAML layout (relative to config/)")
        .add("layout", &CameraConfig::layout, std::string("marker_earuco.yaml"), "", "marker layout (relative to config/)")
        .add("q_body_cam", &CameraConfig::q_body_cam, std::vector<double>{0.7071067811865476, 0, 0, 0.7071067811865476}, "",
             "camera-to-body rotation, w x y z (default: looking down, image top towards the nose)", {-1.0, 1.0})
        .add("t_body_cam", &CameraConfig::t_body_cam, std::vector<double>{0, 0, 0.02}, "m",
             "camera centre in the body frame (forward, right, down)", {-1.0, 1.0});
    t.require("q_body_cam",
              [](const CameraConfig& c) {
                if (c.q_body_cam.size() != 4) return false;
                double n = 0;
                for (double v : c.q_body_cam) n += v * v;
                return std::abs(std::sqrt(n) - 1) < 1e-6;
              },
              "a unit quaternion [w, x, y, z]")
        .require("t_body_cam", [](const CameraConfig& c) { return c.t_body_cam.size() == 3; }, "[x, y, z] in metres");
    return t;
  }();
  return table;
}

CameraExtrinsics extrinsics(const CameraConfig& c) {
  CameraExtrinsics e;
  e.q_body_cam = Eigen::Quaterniond(c.q_body_cam[0], c.q_body_cam[1], c.q_body_cam[2], c.q_body_cam[3]);
  e.t_body_cam = Eigen::Vector3d(c.t_body_cam[0], c.t_body_cam[1], c.t_body_cam[2]);
  return e;
}

std::string config_path(const std::string& file) {
  if (file.empty() || file.front() == '/') return file;
  std::error_code ec;
  if (std::filesystem::is_regular_file(file, ec)) return file;
  return config_dir() + "/" + file;
}

}  // namespace alight::common
