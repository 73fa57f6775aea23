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

const common::ParamTable<CameraConfig>& camera_param_table() {
  static const auto table = [] {
    common::ParamTable<CameraConfig> t("camera");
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

common::CameraExtrinsics extrinsics(const CameraConfig& c) {
  common::CameraExtrinsics e;
  e.q_body_cam = Eigen::Quaterniond(c.q_body_cam[0], c.q_body_cam[1], c.q_body_cam[2], c.q_body_cam[3]);
  e.t_body_cam = Eigen::Vector3d(c.t_body_cam[0], c.t_body_cam[1], c.t_body_cam[2]);
  return e;
}

std::string config_path(const std::string& file) {
  return !file.empty() && file.front() == '/' ? file : std::string(ALIGHT_CONFIG_DIR) + "/" + file;
}

}  // namespace alight::ground_station::vision
