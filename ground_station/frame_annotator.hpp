#pragma once

#include <opencv2/core.hpp>

#include "common/camera_model.hpp"
#include "ground_station/vision/marker_detector.hpp"
#include "protocol/messages.hpp"

namespace alight::ground_station {

// What the ground station made of one frame, drawn over it for the run's video and the live
// view: each detected marker (the one used in green, others in yellow) with its id, the
// measured target (green circle) and the N-step prediction (red cross) projected through the
// frame's own drone pose, and a caption. Pure: the same inputs draw the same picture.
cv::Mat annotate_frame(const cv::Mat& gray, const vision::Detections& detections, const protocol::TargetState& answer,
                       const protocol::ImageFrame& frame, const common::CameraModel& camera,
                       const common::CameraExtrinsics& extrinsics, int scale = 2);

}  // namespace alight::ground_station
