#include "ground_station/frame_handler.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace alight::ground_station {

namespace {
// After this many frames without the target, the region and the previous pose are forgotten.
constexpr int kForgetAfterMisses = 5;
// An altitude under this (a sonar under its range, a drone on the floor) is taken as this.
constexpr double kLowestAltitudeM = 0.1;
}  // namespace

FrameHandler::FrameHandler(const common::Clock& clock, const common::CameraModel& camera, const common::MarkerLayout& layout,
                           const common::CameraExtrinsics& extrinsics, const estimation::FilterParams& filter,
                           vision::SelectorParams selection)
    : clock_(clock),
      camera_(camera),
      layout_(layout),
      extrinsics_(extrinsics),
      detector_(layout),
      poses_(camera, layout),
      selector_(layout, selection),
      filter_(filter) {
  for (const auto& m : layout_.markers) largest_side_m_ = std::max(largest_side_m_, m.side_m);
}

protocol::TargetState FrameHandler::handle(const protocol::ImageFrame& frame) {
  const auto t0 = clock_.now();
  ++stats_.frames;
  protocol::TargetState answer;
  answer.capture_time_ns = frame.capture_time_ns;
  answer.frame_seq = frame.frame_seq;
  // Every answer, detection or not, runs the filter on this frame's capture time.
  std::optional<estimation::Vector4d> measurement;
  auto finish = [&] {
    const auto tf = clock_.now();
    filter_.step(frame.capture_time_ns, measurement);
    answer.filter_valid = filter_.initialized();
    if (answer.filter_valid) {
      answer.filtered = filter_.state();
      answer.predicted = filter_.prediction();
      answer.covariance_diag = filter_.covariance().diagonal();
      answer.prediction_steps = static_cast<uint8_t>(std::min(255, filter_.params().N));
      answer.prediction_horizon_s = filter_.prediction_lead_s();
    }
    const auto t_end = clock_.now();
    answer.filter_ns = (t_end - tf).count();
    answer.total_ns = (t_end - t0).count();
    return answer;
  };
  detections_ = {};
  // The size first: a frame the calibration does not fit costs no decoding (and a JPEG's own
  // header must agree with it, which the decoder checks before any pixel).
  if (frame.width != camera_.width || frame.height != camera_.height) {
    ++stats_.wrong_size;
    if (log_.allow(t0.count())) {
      spdlog::warn("frame {}: {}x{} image, the calibration is for {}x{} ({} such frames)", frame.frame_seq, frame.width,
                   frame.height, camera_.width, camera_.height, stats_.wrong_size);
    }
    return finish();
  }
  if (const auto ec = decoder_.to_gray(frame, gray_)) {
    ++stats_.undecodable;
    if (log_.allow(t0.count())) {
      spdlog::warn("frame {}: pixels not decodable: {} ({} such frames)", frame.frame_seq, ec.message(), stats_.undecodable);
    }
    return finish();
  }
  const auto t1 = clock_.now();
  answer.decode_ns = (t1 - t0).count();
  const cv::Mat img(frame.height, frame.width, CV_8UC1, gray_.data());
  double altitude =
      frame.altitude_valid ? frame.altitude_m : (frame.pose_valid ? -frame.p_world_body.z() : -1);
  // The drone's altitude bounds how small the marker can look, which spares the search a
  // costly step where it cannot be that small. On the floor a sonar reads 0 (under its range).
  const bool altitude_known = frame.altitude_valid || frame.pose_valid;
  detections_ = detector_.detect(
      img, roi_, &tracked_,
      altitude_known
          ? vision::smallest_side_px(camera_, largest_side_m_, std::max(altitude, kLowestAltitudeM))
          : 0);
  tracked_ = detections_;
  const auto& found = detections_;
  const auto t2 = clock_.now();
  answer.detect_ns = (t2 - t1).count();

  vision::PoseHints hints;
  hints.previous = previous_;
  if (frame.pose_valid) hints.up_cam = vision::level_up_in_camera(frame.q_world_body, extrinsics_);
  std::vector<vision::MarkerPose> solved;
  for (const auto& m : found.markers) {
    if (auto p = poses_.solve(m, hints)) solved.push_back(*p);
  }
  std::optional<vision::MarkerPose> chosen;
  if (selector_.params().policy == vision::SelectionPolicy::kJoint) {
    chosen = poses_.solve_joint(found.markers, hints);
  }
  if (altitude < 0 && !solved.empty()) altitude = solved.front().T_cam_target.translation().norm();
  if (!chosen) {
    if (const auto pick = selector_.select(solved, altitude)) chosen = solved[*pick];
  }
  answer.pose_ns = (clock_.now() - t2).count();

  if (!chosen) {
    ++stats_.no_marker;
    if (++misses_ >= kForgetAfterMisses) {
      roi_.reset();
      previous_.reset();
    }
    return finish();
  }
  misses_ = 0;
  roi_ = found.region;
  previous_ = chosen->T_cam_target;
  if (!frame.pose_valid) {
    ++stats_.no_drone_pose;
    return finish();
  }
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  T_world_body.linear() = frame.q_world_body.normalized().toRotationMatrix();
  T_world_body.translation() = frame.p_world_body;
  const auto m = vision::target_in_world(T_world_body, extrinsics_, chosen->T_cam_target);
  ++stats_.detected;
  if (frame.target_pose_valid) check_stamps(frame, m.p_world);
  answer.detected = true;
  answer.measured << m.p_world, m.heading_rad;
  measurement = answer.measured;
  const size_t index = chosen->layout_indices.front();
  answer.marker_used = chosen->layout_indices.size() > 1
                           ? protocol::MarkerUsed::kJoint
                           : (layout_.markers[index].side_m >= largest_side_m_ ? protocol::MarkerUsed::kOuter
                                                                                              : protocol::MarkerUsed::kInner);
  answer.marker_id = chosen->layout_indices.size() > 1 ? 0 : static_cast<uint16_t>(layout_.markers[index].id);
  return finish();
}

void FrameHandler::check_stamps(const protocol::ImageFrame& frame, const Eigen::Vector3d& marker) {
  estimation::PairedImage image;
  image.stamp_ns = frame.capture_time_ns;
  image.p_drone = frame.p_world_body;
  image.q_drone = frame.q_world_body.normalized();
  image.v_drone = frame.v_world_body;
  image.p_platform = frame.p_world_target;
  image.p_marker = marker;
  const auto said = stamp_offset_.update(image);
  stats_.stamp_offset = stamp_offset_.settled();
  const auto& s = stats_.stamp_offset;
  if (said == estimation::StampOffsetEstimator::Warning::kOff) {
    spdlog::warn(
        "the poses sent with the images are {:.1f} ms (+- {:.1f}) {} the instants the images show, "
        "which misplaces the marker as the drone moves: the stamps' calibration is off "
        "(runner.stamp_offset_s); fly the calibration mission and run calibrate-rig",
        std::abs(s->offset_s) * 1e3, s->sigma_s * 1e3,
        s->offset_s < 0 ? "older than" : "newer than");
  } else if (said == estimation::StampOffsetEstimator::Warning::kDrifting) {
    spdlog::warn(
        "the poses sent with the images have moved from {:+.1f} ms to {:+.1f} ms (+- {:.1f}) from "
        "the instants the images show since the estimate settled: the camera's or the mocap's "
        "latency changed",
        *stamp_offset_.first_settled_s() * 1e3, s->offset_s * 1e3, s->sigma_s * 1e3);
  }
}

}  // namespace alight::ground_station
