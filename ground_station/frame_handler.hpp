#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "common/camera_model.hpp"
#include "common/clock.hpp"
#include "common/log_limiter.hpp"
#include "common/marker_layout.hpp"
#include "ground_station/estimation/stamp_offset.hpp"
#include "ground_station/estimation/target_filter.hpp"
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
  // How far the images are from the poses paired with them, once the online fit settles.
  std::optional<estimation::StampOffset> stamp_offset;
};

// Turns one drone's ImageFrames into TargetState answers, with no sockets or threads inside:
// decode, detect (tracking a region of interest from frame to frame), solve the pose with the
// drone's attitude as the level prior, choose the marker, place the target in the world frame,
// then the Kalman filter on the frame's capture time and the N-step prediction. One handler a
// drone: the filter is that drone's estimate of its target.
class FrameHandler {
 public:
  FrameHandler(const common::Clock& clock, const common::CameraModel& camera, const common::MarkerLayout& layout,
               const common::CameraExtrinsics& extrinsics, const estimation::FilterParams& filter,
               vision::SelectorParams selection = {});

  protocol::TargetState handle(const protocol::ImageFrame& frame);

  const FrameHandlerStats& stats() const { return stats_; }
  const estimation::TargetFilter& filter() const { return filter_; }
  const std::vector<uint8_t>& last_gray() const { return gray_; }
  const vision::Detections& last_detections() const { return detections_; }

 private:
  // The online fit of the images' offset from their poses, from a frame whose marker was
  // placed at `marker` (world) and that carries the platform's pose; warns as it says to.
  void check_stamps(const protocol::ImageFrame& frame, const Eigen::Vector3d& marker);

  const common::Clock& clock_;
  common::CameraModel camera_;
  common::MarkerLayout layout_;
  double largest_side_m_ = 0;  // the layout's outer marker, for the answer's marker_used
  common::CameraExtrinsics extrinsics_;
  protocol::ImageDecoder decoder_;
  vision::MarkerDetector detector_;
  vision::PoseEstimator poses_;
  vision::MarkerSelector selector_;
  estimation::TargetFilter filter_;
  estimation::StampOffsetEstimator stamp_offset_;
  std::vector<uint8_t> gray_;
  vision::Detections detections_;
  vision::Detections tracked_;  // the last decoded frame's, to track into the next
  std::optional<cv::Rect> roi_;
  std::optional<Eigen::Isometry3d> previous_;
  int misses_ = 0;
  FrameHandlerStats stats_;
  common::LogLimiter log_;  // a peer's bad frames: at most a warning a second
};

}  // namespace alight::ground_station
