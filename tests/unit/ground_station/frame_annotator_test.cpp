// The annotated camera view: the marker in use outlined in green where it was detected, the
// prediction drawn in red where the frame's pose projects it, and nothing drawn for what the
// answer does not have.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "common/camera_config.hpp"
#include "ground_station/frame_annotator.hpp"
#include "sim/marker_renderer.hpp"

namespace alight::ground_station {
namespace {

bool colour_near(const cv::Mat& bgr, cv::Point2f p, const cv::Vec3b& want, int radius) {
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = static_cast<int>(p.x) + dx, y = static_cast<int>(p.y) + dy;
      if (x < 0 || y < 0 || x >= bgr.cols || y >= bgr.rows) continue;
      const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
      if (std::abs(c[0] - want[0]) < 30 && std::abs(c[1] - want[1]) < 30 && std::abs(c[2] - want[2]) < 30) return true;
    }
  }
  return false;
}

TEST(FrameAnnotator, DrawsTheMarkerInUseAndThePredictionWhereTheyAre) {
  const auto camera = common::load_camera_model(common::config_path("camera_ardrone2_bottom.yaml"));
  const auto layout = common::load_marker_layout(common::config_path("marker_earuco.yaml"));
  const common::CameraExtrinsics mount = common::extrinsics(common::CameraConfig{});
  sim::MarkerRenderer renderer(camera, layout);
  std::mt19937 rng(1);
  // The drone 1.2 m over the plate centre (world origin, plate top at z = -0.2), level, nose along x.
  protocol::ImageFrame frame;
  frame.pose_valid = true;
  frame.p_world_body = Eigen::Vector3d(0, 0, -1.4);
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  T_world_body.translation() = frame.p_world_body;
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
  T_body_cam.linear() = mount.q_body_cam.toRotationMatrix();
  T_body_cam.translation() = mount.t_body_cam;
  Eigen::Isometry3d T_world_target = Eigen::Isometry3d::Identity();
  T_world_target.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  T_world_target.translation() = Eigen::Vector3d(0, 0, -0.2);
  const Eigen::Isometry3d T_cam_target = (T_world_body * T_body_cam).inverse() * T_world_target;
  const cv::Mat gray = renderer.render(T_cam_target, {}, rng);

  vision::Detections det;
  vision::DetectedMarker outer;
  outer.id = layout.markers[0].id;
  const auto corners = renderer.project_corners(T_cam_target, 0);
  for (int k = 0; k < 4; ++k) outer.corners[k] = cv::Point2f(static_cast<float>(corners[k].x()), static_cast<float>(corners[k].y()));
  det.markers.push_back(outer);

  protocol::TargetState answer;
  answer.detected = true;
  answer.marker_id = static_cast<uint16_t>(outer.id);
  answer.marker_used = protocol::MarkerUsed::kOuter;
  answer.measured << 0, 0, -0.2, 0;
  answer.filter_valid = true;
  answer.predicted << 0.2, 0.1, -0.2, 0, 0, 0, 0, 0;  // 20 cm ahead, 10 cm right
  const cv::Mat out = annotate_frame(gray, det, answer, frame, camera, mount, 2);
  cv::imwrite(std::string(ALIGHT_TEST_OUTPUT_DIR) + "/annotated_frame.png", out);  // for a look
  ASSERT_EQ(out.type(), CV_8UC3);
  ASSERT_EQ(out.cols, 2 * camera.width);
  const cv::Vec3b green(60, 200, 60), red(40, 40, 230);
  for (const auto& c : outer.corners) EXPECT_TRUE(colour_near(out, c * 2, green, 3));
  // The prediction, projected by hand: ahead is up the image, right is right.
  const Eigen::Vector3d p_cam = (T_world_body * T_body_cam).inverse() * Eigen::Vector3d(0.2, 0.1, -0.2);
  const Eigen::Vector2d px = camera.project(p_cam);
  EXPECT_LT(px.y(), camera.cy);
  EXPECT_GT(px.x(), camera.cx);
  EXPECT_TRUE(colour_near(out, cv::Point2f(static_cast<float>(2 * px.x()), static_cast<float>(2 * px.y())), red, 2));
  // No filter, no detection: nothing but the picture and its caption.
  protocol::TargetState none;
  const cv::Mat bare = annotate_frame(gray, {}, none, frame, camera, mount, 2);
  EXPECT_FALSE(colour_near(bare, cv::Point2f(static_cast<float>(2 * px.x()), static_cast<float>(2 * px.y())), red, 4));
  EXPECT_FALSE(colour_near(bare, outer.corners[0] * 2, green, 3));
}

}  // namespace
}  // namespace alight::ground_station
