#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>

namespace alight::common {

// A calibrated pinhole camera with OpenCV's distortion model (k1, k2, p1, p2, k3) in OpenCV's
// camera frame (x right, y down, z out of the lens). Plain Eigen, so the simulator, the ground
// station and the tests share it without sharing OpenCV types.
struct CameraModel {
  int width = 320;   // px
  int height = 240;  // px
  double fx = 320, fy = 320, cx = 159.5, cy = 119.5;  // px
  std::array<double, 5> dist{};                       // k1, k2, p1, p2, k3

  // Pixel of a point in the camera frame (z > 0), distortion applied.
  Eigen::Vector2d project(const Eigen::Vector3d& p_cam) const;
  // Normalised, undistorted image coordinates (x/z, y/z) of a pixel (iterative inverse).
  Eigen::Vector2d undistort(const Eigen::Vector2d& px) const;
  Eigen::Matrix3d K() const;
  bool has_distortion() const;
};

// Reads the layout cv::FileStorage writes for a calibration: image_width, image_height,
// camera_matrix and distortion_coefficients (!!opencv-matrix). Throws ConfigError naming the
// file and the key on anything missing or out of range.
CameraModel load_camera_model(const std::string& path);

// The camera's mounting on the body: p_body = R_body_cam p_cam + t_body_cam.
struct CameraExtrinsics {
  Eigen::Quaterniond q_body_cam = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_body_cam = Eigen::Vector3d::Zero();  // m
};

}  // namespace alight::common
