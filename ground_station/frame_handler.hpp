#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "common/camera_model.hpp"
#include "common/clock.hpp"
#include "common/marker_layout.hpp"
#include "ground_station/vision/marker_detector.hpp"
#include "ground_station/vision/marker_pose.hpp"
#include "ground_station/vision/target_measurement.hpp"
#include "protocol/image_codec.hpp"
#include "protocol/messages.hpp"

namespace alight::ground_station {

struct FrameHandlerStats {
  uint64_t frames = 0;
  uint64_t undecodable = 0;     // pixels that do not decode
  uint64_t wrong_size = 0;      // image size other than the calibration's
  uint64_t detected = 0;        // a marker measured in the world frame
  uint64_t no_drone_pose = 0;   // a marker seen, but the frame carried no mocap pose: not used
  uint64_t no_marker = 0;
};

// Turns one ImageFrame into its TargetState answer, with no sockets or threads inside: decode,
// detect (tracking a region of interest from frame to frame), solve the pose with the drone's
// attitude as the level prior, choose the marker, and place the target in the world frame.
// The Kalman filter and the N-step prediction come with the estimator (issue 6); until then
// filter_valid is false and only the measurement is filled.
class FrameHandler {
 public:
  FrameHandler(const common::Clock& clock, const common::CameraModel& camera, const common::MarkerLayout& layout,
               const common::CameraExtrinsics& extrinsics, vision::SelectorParams selection = {});

  protocol::TargetState handle(const protocol::ImageFrame& frame);

  const FrameHandlerStats& stats() const { return stats_; }
  const std::vector<uint8_t>& last_gray() const { return gray_; }

 private:
  const common::Clock& clock_;
  common::CameraModel camera_;
  common::MarkerLayout layout_;
  common::CameraExtrinsics extrinsics_;
  protocol::ImageDecoder decoder_;
  vision::MarkerDetector detector_;
  vision::PoseEstimator poses_;
  vision::MarkerSelector selector_;
  std::vector<uint8_t> gray_;
  std::optional<cv::Rect> roi_;
  std::optional<Eigen::Isometry3d> previous_;
  int misses_ = 0;
  FrameHandlerStats stats_;
};

}  // namespace alight::ground_station
