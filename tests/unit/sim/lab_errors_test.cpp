// A real lab's errors where they act: the true camera and mount against the files, the mocap
// rigid bodies' origins, the images' stamps, and the link's delays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/camera_config.hpp"
#include "common/quaternion.hpp"
#include "sim/world.hpp"

namespace alight::sim {
namespace {

constexpr double kDeg = M_PI / 180;

TEST(CameraErrors, TheTrueCameraIsTheNominalOneWithTheErrors) {
  common::CameraModel nominal;
  nominal.dist = {0.01, 0, 0, 0, 0};
  CameraErrors e;
  EXPECT_FALSE(e.any());
  e.focal_scale = 0.03;
  e.principal_point_px = {4, -3};
  e.distortion = {-0.08, 0.02, 0, 0, 0};
  EXPECT_TRUE(e.any());
  const auto c = true_camera(nominal, e);
  EXPECT_DOUBLE_EQ(c.fx, nominal.fx * 1.03);
  EXPECT_DOUBLE_EQ(c.fy, nominal.fy * 1.03);
  EXPECT_DOUBLE_EQ(c.cx, nominal.cx + 4);
  EXPECT_DOUBLE_EQ(c.cy, nominal.cy - 3);
  EXPECT_DOUBLE_EQ(c.dist[0], -0.07);
  EXPECT_DOUBLE_EQ(c.dist[1], 0.02);
  EXPECT_EQ(c.width, nominal.width);
}

TEST(CameraErrors, APitchedMountLooksForwardByThePitch) {
  const auto nominal = common::extrinsics(common::CameraConfig{});
  CameraErrors e;
  e.mount_rotation_rad = {0, 1.5 * kDeg, 0};
  e.mount_offset_m = {0.01, 0, 0};
  const auto m = true_mount(nominal, e);
  // The optical axis (camera z) in the body frame: straight down nominally, tipped towards
  // the nose (body +x) by the pitch.
  const Eigen::Vector3d axis = m.q_body_cam * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR((nominal.q_body_cam * Eigen::Vector3d::UnitZ()).x(), 0, 1e-12);
  EXPECT_NEAR(std::atan2(axis.x(), axis.z()), 1.5 * kDeg, 1e-12);
  EXPECT_NEAR(axis.y(), 0, 1e-12);
  EXPECT_EQ(m.t_body_cam, nominal.t_body_cam + Eigen::Vector3d(0.01, 0, 0));
}

TEST(DelayDistribution, HasTheMedianAndThe99thPercentileAskedFor) {
  DelayDistribution d(0.025, 0.080);
  std::mt19937 rng(3);
  std::vector<double> x(100000);
  for (auto& v : x) v = d.draw(rng);
  std::sort(x.begin(), x.end());
  EXPECT_NEAR(x[x.size() / 2], 0.025, 0.0005);
  EXPECT_NEAR(x[x.size() * 99 / 100], 0.080, 0.003);
  EXPECT_GT(x.front(), 0);
  DelayDistribution fixed(0.02, 0);
  EXPECT_EQ(fixed.draw(rng), 0.02);
}

struct WorldFixture : ::testing::Test {
  common::CameraModel camera =
      common::load_camera_model(common::config_path("camera_ardrone2_bottom.yaml"));
  common::MarkerLayout layout =
      common::load_marker_layout(common::config_path("marker_earuco.yaml"));
  common::CameraExtrinsics mount = common::extrinsics(common::CameraConfig{});
  Scenario quiet() const {
    Scenario s;
    s.mocap.position_noise_m = 0;
    s.mocap.angle_noise_rad = 0;
    s.camera.noise_sigma = 0;
    return s;
  }
};

// The mocap reports the rigid bodies' origins: the drone's airframe pose composed with its
// pivot, and the plate's centre moved by the platform's.
TEST_F(WorldFixture, MocapTracksTheRigidBodiesOriginsNotTheBodies) {
  Scenario s = quiet();
  s.drone_start = {0.3, -0.2, 0.7};
  s.drone_pivot = {{0, 0, 10 * kDeg}, {0.01, 0.02, 0}};
  s.vehicle.start = {0.5, -0.5, 0.4};
  s.platform_pivot = {{0, 0, -5 * kDeg}, {0.03, 0, 0}};
  World w(s, camera, layout, mount);
  int checked = 0;
  for (int i = 0; i < 100; ++i) {
    const auto step = w.step({0, 0, 0, 0}, 0.001);
    if (step.drone_mocap) {
      const auto& d = w.drone().state();
      EXPECT_NEAR((step.drone_mocap->p - (d.p + d.q * Eigen::Vector3d(0.01, 0.02, 0))).norm(), 0,
                  1e-12);
      EXPECT_NEAR(step.drone_mocap->q.angularDistance(
                      d.q * Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitZ())),
                  0, 1e-9);
      ++checked;
    }
    if (step.ugv_mocap) {
      const auto& v = w.vehicle().state();
      const Eigen::Vector3d centre = v.plate_centre(s.vehicle.plate_height_m);
      // 3 cm along the plate's heading (0.4 rad), its yaw 5 degrees short of the plate's.
      EXPECT_NEAR(
          (step.ugv_mocap->p - (centre + 0.03 * Eigen::Vector3d(std::cos(0.4), std::sin(0.4), 0)))
              .norm(),
          0, 1e-12);
      EXPECT_NEAR(common::yaw_of(step.ugv_mocap->q), 0.4 - 5 * kDeg, 1e-9);
    }
  }
  EXPECT_GT(checked, 5);
}

// An image's stamp is its true mid-exposure plus the offset, scattered by the jitter; the
// image itself is drawn at the true time.
TEST_F(WorldFixture, CaptureStampsCarryTheOffsetAndTheJitter) {
  Scenario s = quiet();
  s.stamp_offset_s = 0.025;
  s.stamp_jitter_s = 0.003;
  World w(s, camera, layout, mount);
  Scenario exact = quiet();
  World truth(exact, camera, layout, mount);
  std::vector<double> late;
  while (late.size() < 400) {
    w.step({0, 0, 0, 0}, 0.001);
    truth.step({0, 0, 0, 0}, 0.001);
    if (!w.camera_due()) continue;
    const auto shot = w.capture();
    const auto ideal = truth.capture();
    EXPECT_NEAR(shot.mid_exposure_s, w.time() - s.camera.exposure_s / 2, 1e-12);
    EXPECT_EQ(ideal.capture_time_s, ideal.mid_exposure_s);
    EXPECT_EQ(cv::norm(shot.image, ideal.image, cv::NORM_INF), 0) << "the stamp changed the image";
    late.push_back(shot.capture_time_s - shot.mid_exposure_s);
  }
  const double mean =
      std::accumulate(late.begin(), late.end(), 0.0) / static_cast<double>(late.size());
  double var = 0;
  for (double l : late) var += (l - mean) * (l - mean);
  const double sd = std::sqrt(var / static_cast<double>(late.size() - 1));
  EXPECT_NEAR(mean, 0.025, 0.0005);
  EXPECT_NEAR(sd, 0.003, 0.0004);
}

}  // namespace
}  // namespace alight::sim
