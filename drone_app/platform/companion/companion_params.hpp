#pragma once

#include <string>
#include <vector>

#include "common/params.hpp"
#include "drone_app/platform/v4l2/v4l2_camera.hpp"

namespace alight::drone_app::companion {

// Where the companion takes the drone's pose from: its autopilot's estimate over MAVLink (the
// mocap feeding that estimator), or the lab's mocap directly.
enum class PoseInput { kAutopilot, kMocap };

// The "companion" section of drone_app's configuration, for --platform companion.
struct CompanionConfig {
  std::string camera_device = "/dev/video0";
  int camera_width = 640;
  int camera_height = 480;
  v4l2::PixelFormat camera_format = v4l2::PixelFormat::kYuyv;
  double camera_fps = 30;
  PoseInput pose = PoseInput::kAutopilot;
  // The camera's centre in the body frame (x forward, y right, z down), m: where ArduPilot's
  // vector to the target starts (its PLND_CAM_POS must say the same).
  std::vector<double> camera_position_m = {0, 0, 0};
};

const common::ParamTable<CompanionConfig>& companion_param_table();
v4l2::V4l2CameraParams camera_params(const CompanionConfig& c);

}  // namespace alight::drone_app::companion
