#include <gtest/gtest.h>

#include "common/quaternion.hpp"
#include "ground_station/frame_handler.hpp"
#include "protocol/image_codec.hpp"
#include "vision_scenes.hpp"

namespace alight::ground_station {
namespace {

// The drone 0.8 m above a level target, both yawed; the camera mounted as configured by
// default. Returns the frame the drone would send and the target's true world pose.
struct Scene {
  protocol::ImageFrame frame;
  Eigen::Vector3d p_target;
  double psi_target;
};

Scene make_scene(const common::CameraModel& cam, const common::CameraExtrinsics& ext, double psi_drone, double psi_target,
                 std::mt19937& rng, int64_t capture_time_ns = 123456789) {
  Scene s;
  s.psi_target = psi_target;
  s.p_target = Eigen::Vector3d(0.62, -0.31, -0.2);
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  T_world_body.linear() = common::from_yaw(psi_drone).toRotationMatrix();
  T_world_body.translation() = Eigen::Vector3d(0.55, -0.35, -1.0);
  Eigen::Isometry3d T_world_target = Eigen::Isometry3d::Identity();
  T_world_target.linear().col(0) = Eigen::Vector3d(std::cos(psi_target), std::sin(psi_target), 0);
  T_world_target.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  T_world_target.linear().col(1) = T_world_target.linear().col(2).cross(T_world_target.linear().col(0));
  T_world_target.translation() = s.p_target;
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
  T_body_cam.linear() = ext.q_body_cam.toRotationMatrix();
  T_body_cam.translation() = ext.t_body_cam;
  const Eigen::Isometry3d T_cam_target = (T_world_body * T_body_cam).inverse() * T_world_target;
  const sim::MarkerRenderer r(cam, common::default_earuco_layout());
  const cv::Mat img = r.render(T_cam_target, vision::testing::realistic(), rng);
  s.frame.capture_time_ns = capture_time_ns;
  s.frame.frame_seq = 7;
  s.frame.width = static_cast<uint16_t>(cam.width);
  s.frame.height = static_cast<uint16_t>(cam.height);
  s.frame.format = protocol::PixelFormat::kGray8;
  s.frame.pixels.assign(img.data, img.data + img.total());
  s.frame.pose_valid = true;
  s.frame.p_world_body = T_world_body.translation();
  s.frame.q_world_body = Eigen::Quaterniond(T_world_body.linear());
  s.frame.altitude_valid = true;
  s.frame.altitude_m = 0.8;
  return s;
}

class FrameHandlerTest : public ::testing::Test {
 protected:
  common::ManualClock clock_;
  common::CameraModel cam_;
  common::CameraExtrinsics ext_ = [] {
    common::CameraExtrinsics e;
    e.q_body_cam = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
    e.t_body_cam = Eigen::Vector3d(0, 0, 0.02);
    return e;
  }();
  FrameHandler handler_{clock_, cam_, common::default_earuco_layout(), ext_, estimation::FilterParams{}};
  std::mt19937 rng_{1};
};

TEST_F(FrameHandlerTest, MeasuresTheTargetInTheWorldFrame) {
  std::vector<double> errors;
  for (int k = 0; k < 30; ++k) {
    const int64_t t = 123456789 + k * 16'666'667;
    const auto s = make_scene(cam_, ext_, 0.3 * k, 0.8 - 0.5 * k, rng_, t);
    const auto a = handler_.handle(s.frame);
    ASSERT_TRUE(a.detected) << k;
    EXPECT_EQ(a.capture_time_ns, t);
    EXPECT_EQ(a.frame_seq, 7u);
    EXPECT_TRUE(a.filter_valid);
    // 0.8 m is below the 1.15 m switch: the inner marker, as in the paper.
    EXPECT_EQ(a.marker_used, protocol::MarkerUsed::kInner);
    EXPECT_EQ(a.marker_id, 979);
    errors.push_back((a.measured.head<3>() - s.p_target).norm());
    // The inner marker is 20 px here: a few millimetres typically, a few centimetres at worst.
    EXPECT_LT(errors.back(), 0.03) << k;
    EXPECT_LT(std::abs(common::wrap_angle(a.measured[3] - s.psi_target)), 2 * M_PI / 180) << k;
  }
  EXPECT_EQ(handler_.stats().detected, 30u);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.01);
}

TEST_F(FrameHandlerTest, JpegFramesGiveTheSameMeasurement) {
  auto s = make_scene(cam_, ext_, 0.2, 1.0, rng_);
  const auto raw = handler_.handle(s.frame);
  protocol::JpegEncoder enc(90);
  std::vector<uint8_t> jpeg;
  ASSERT_FALSE(enc.encode_gray(s.frame.pixels, s.frame.width, s.frame.height, jpeg));
  s.frame.format = protocol::PixelFormat::kJpeg;
  s.frame.pixels = jpeg;
  const auto j = handler_.handle(s.frame);
  ASSERT_TRUE(j.detected);
  EXPECT_LT((j.measured.head<3>() - raw.measured.head<3>()).norm(), 0.005);
}

TEST_F(FrameHandlerTest, BadFramesAreCountedAndAnswered) {
  auto s = make_scene(cam_, ext_, 0.0, 0.0, rng_);
  auto no_pose = s.frame;
  no_pose.pose_valid = false;
  EXPECT_FALSE(handler_.handle(no_pose).detected);
  EXPECT_EQ(handler_.stats().no_drone_pose, 1u);
  auto corrupt = s.frame;
  corrupt.format = protocol::PixelFormat::kJpeg;
  corrupt.pixels.assign(500, 0x11);
  const auto a = handler_.handle(corrupt);
  EXPECT_FALSE(a.detected);
  EXPECT_EQ(a.frame_seq, 7u);  // still answered, so the drone sees the frame was handled
  EXPECT_EQ(handler_.stats().undecodable, 1u);
  auto small = s.frame;
  small.width = 160;
  small.height = 120;
  small.pixels.assign(160 * 120, 128);
  EXPECT_FALSE(handler_.handle(small).detected);
  EXPECT_EQ(handler_.stats().wrong_size, 1u);
  auto empty = s.frame;
  std::fill(empty.pixels.begin(), empty.pixels.end(), 128);
  EXPECT_FALSE(handler_.handle(empty).detected);
  EXPECT_EQ(handler_.stats().no_marker, 1u);
}

// A frame of another size than the calibration's is refused before any decoding: a peer cannot
// make the station decompress images it will not use.
TEST_F(FrameHandlerTest, AWrongSizeJpegIsNotDecoded) {
  auto s = make_scene(cam_, ext_, 0.0, 0.0, rng_);
  protocol::JpegEncoder enc;
  auto big = s.frame;
  big.width = 1280;
  big.height = 720;
  std::vector<uint8_t> gray(1280 * 720, 100);
  ASSERT_FALSE(enc.encode_gray(gray, 1280, 720, big.pixels));
  big.format = protocol::PixelFormat::kJpeg;
  const auto a = handler_.handle(big);
  EXPECT_EQ(handler_.stats().wrong_size, 1u);
  EXPECT_EQ(handler_.stats().undecodable, 0u);
  EXPECT_EQ(a.decode_ns, 0);
}

}  // namespace
}  // namespace alight::ground_station
