#include "ground_station/frame_annotator.hpp"

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <optional>

namespace alight::ground_station {

namespace {

const cv::Scalar kGreen(60, 200, 60), kYellow(0, 210, 230), kRed(40, 40, 230), kWhite(255, 255, 255);

// Where a world point falls in the frame's image, seen from the drone's pose at capture.
std::optional<cv::Point2f> project_world(const Eigen::Vector3d& p_world, const protocol::ImageFrame& f,
                                         const common::CameraModel& camera, const common::CameraExtrinsics& e,
                                         double scale) {
  if (!f.pose_valid) return std::nullopt;
  const Eigen::Quaterniond q_world_cam = f.q_world_body.normalized() * e.q_body_cam;
  const Eigen::Vector3d p_world_cam = f.p_world_body + f.q_world_body.normalized() * e.t_body_cam;
  const Eigen::Vector3d p_cam = q_world_cam.conjugate() * (p_world - p_world_cam);
  if (p_cam.z() <= 0.01) return std::nullopt;
  const Eigen::Vector2d px = camera.project(p_cam);
  return cv::Point2f(static_cast<float>((px.x() + 0.5) * scale - 0.5), static_cast<float>((px.y() + 0.5) * scale - 0.5));
}

}  // namespace

cv::Mat annotate_frame(const cv::Mat& gray, const vision::Detections& detections, const protocol::TargetState& answer,
                       const protocol::ImageFrame& frame, const common::CameraModel& camera,
                       const common::CameraExtrinsics& extrinsics, int scale) {
  cv::Mat big, out;
  cv::resize(gray, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  cv::cvtColor(big, out, cv::COLOR_GRAY2BGR);
  const float s = static_cast<float>(scale);
  for (const auto& m : detections.markers) {
    const bool used = answer.detected && m.id == answer.marker_id;
    std::vector<cv::Point> poly;
    for (const auto& c : m.corners) poly.emplace_back(cv::Point(static_cast<int>(c.x * s + s / 2), static_cast<int>(c.y * s + s / 2)));
    cv::polylines(out, poly, true, used ? kGreen : kYellow, used ? 3 : 2, cv::LINE_AA);
    cv::circle(out, poly[0], 4, used ? kGreen : kYellow, cv::FILLED, cv::LINE_AA);  // corner 0: the marker's top left
    cv::putText(out, std::to_string(m.id), poly[0] + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                used ? kGreen : kYellow, 1, cv::LINE_AA);
  }
  if (answer.detected) {
    if (const auto p = project_world(answer.measured.head<3>(), frame, camera, extrinsics, s)) {
      cv::circle(out, *p, 9, kGreen, 2, cv::LINE_AA);
    }
  }
  if (answer.filter_valid) {
    if (const auto p = project_world(answer.predicted.head<3>(), frame, camera, extrinsics, s)) {
      cv::drawMarker(out, *p, kRed, cv::MARKER_CROSS, 22, 2, cv::LINE_AA);
    }
  }
  char caption[160];
  const char* used = answer.marker_used == protocol::MarkerUsed::kOuter   ? "outer"
                     : answer.marker_used == protocol::MarkerUsed::kInner ? "inner"
                     : answer.marker_used == protocol::MarkerUsed::kJoint ? "joint"
                                                                          : "none";
  std::snprintf(caption, sizeof caption, "frame %u  alt %.2f m  marker %s  sigma %.3f m", answer.frame_seq,
                frame.altitude_valid ? frame.altitude_m : -frame.p_world_body.z(), used,
                std::sqrt(std::max(0.0, std::max(answer.covariance_diag[0], answer.covariance_diag[1]))));
  cv::rectangle(out, cv::Rect(0, 0, out.cols, 22), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(out, caption, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.48, kWhite, 1, cv::LINE_AA);
  return out;
}

}  // namespace alight::ground_station
