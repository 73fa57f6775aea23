// The rig calibration on flights made up here: the drone's and the platform's mocap tracks at
// 120 Hz and the marker's corners in 30 images a second, drawn through a known rig (the
// camera tipped and shifted in the drone's mocap body, the stamps late, the marker turned and
// shifted in the platform's body) with 0.3 px of corner noise. The estimate must find that rig;
// a flight without the motion a value needs must be refused with the motion named.
#include "ground_station/rig/rig_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "common/camera_config.hpp"
#include "common/marker_layout.hpp"

namespace alight::ground_station::rig {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

Eigen::Isometry3d pose(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

Eigen::Matrix3d rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The drone's motion over the plate (world z down), as a function of time: its height above
// the plate, its heading, and its sideways offset from above the marker.
struct Motion {
  std::function<double(double)> height = [](double t) {
    return t < 8 ? 0.6 : (t < 16 ? 1.0 : 1.4);
  };
  std::function<double(double)> yaw = [](double t) {
    return 0.8 * std::sin(2 * std::numbers::pi * t / 8);
  };
  std::function<Eigen::Vector2d(double)> side = [](double t) {
    return Eigen::Vector2d(0.15 * std::sin(2 * std::numbers::pi * t / 5),
                           0.12 * std::sin(2 * std::numbers::pi * t / 7));
  };
  double tilt_rad = 3 * kDeg;
};

struct RigFlight : ::testing::Test {
  common::CameraModel camera =
      common::load_camera_model(common::config_path("camera_ardrone2_bottom.yaml"));
  common::MarkerLayout layout =
      common::load_marker_layout(common::config_path("marker_earuco.yaml"));
  Rig nominal, truth;
  // Where the marker is: 0.2 m above the floor, turned 0.3 rad.
  Eigen::Isometry3d T_world_target;

  RigFlight() {
    const auto mount = common::extrinsics(common::CameraConfig{});
    nominal.T_body_cam = pose(mount.t_body_cam, mount.q_body_cam.toRotationMatrix());
    // The target frame's z is up, the platform body's down (the station's convention).
    nominal.T_platform_target =
        pose(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, -1, -1).asDiagonal());
    truth.T_body_cam =
        pose(mount.t_body_cam + Eigen::Vector3d(0.01, -0.006, 0.004),
             rpy(0.5 * kDeg, 1.5 * kDeg, -0.8 * kDeg) * mount.q_body_cam.toRotationMatrix());
    truth.stamp_offset_s = 0.025;
    truth.T_platform_target =
        pose(Eigen::Vector3d(0.03, -0.01, 0), rpy(0, 0, 1.0 * kDeg)) * nominal.T_platform_target;
    T_world_target = pose(Eigen::Vector3d(0.4, -0.3, -0.2),
                          rpy(0, 0, 0.3) * Eigen::Vector3d(1, -1, -1).asDiagonal());
  }

  struct Flight {
    PoseTrack drone, platform;
    std::vector<View> views;
  };

  // The drone's mocap body at t.
  Eigen::Isometry3d drone_at(const Motion& m, double t) const {
    const Eigen::Vector2d side = m.side(t);
    const Eigen::Vector3d above =
        T_world_target.translation() + Eigen::Vector3d(side.x(), side.y(), -m.height(t));
    return pose(above, rpy(m.tilt_rad * std::sin(2 * std::numbers::pi * t / 3),
                           m.tilt_rad * std::cos(2 * std::numbers::pi * t / 4), m.yaw(t)));
  }

  Flight fly(const Motion& m, double duration_s = 24) const { return fly(m, camera, duration_s); }
  // Drawn through `seen_by`, which need not be the camera the calibration is given.
  Flight fly(const Motion& m, const common::CameraModel& seen_by, double duration_s) const {
    Flight f;
    const Eigen::Isometry3d platform_body = T_world_target * truth.T_platform_target.inverse();
    for (int i = 0; i * (1.0 / 120) <= duration_s + 0.5; ++i) {
      const double t = i / 120.0;
      f.drone.add(static_cast<int64_t>(std::llround(t * 1e9)), drone_at(m, t));
      f.platform.add(static_cast<int64_t>(std::llround(t * 1e9)), platform_body);
    }
    f.drone.sort();
    f.platform.sort();
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0, 0.3);
    for (int k = 12; k / 30.0 < duration_s - 0.3; ++k) {
      const double stamp = k / 30.0, shown = stamp - truth.stamp_offset_s;
      const Eigen::Isometry3d T_cam_target =
          (drone_at(m, shown) * truth.T_body_cam).inverse() * T_world_target;
      View v;
      v.stamp_ns = static_cast<int64_t>(std::llround(stamp * 1e9));
      v.T_cam_target = T_cam_target;
      for (size_t i = 0; i < layout.markers.size(); ++i) {
        std::vector<Eigen::Vector2d> px;
        for (const auto& c : layout.corners(i)) {
          const Eigen::Vector3d p = T_cam_target * c;
          const Eigen::Vector2d q = seen_by.project(p);
          if (p.z() < 0.05 || q.x() < 2 || q.y() < 2 || q.x() > camera.width - 3 ||
              q.y() > camera.height - 3)
            break;
          px.push_back(q);
        }
        if (px.size() < 4) continue;
        for (size_t j = 0; j < 4; ++j) {
          v.object_points.push_back(layout.corners(i)[j]);
          v.pixels.push_back(px[j] + Eigen::Vector2d(noise(rng), noise(rng)));
        }
      }
      if (!v.object_points.empty()) f.views.push_back(std::move(v));
    }
    return f;
  }
};

TEST_F(RigFlight, ACalibrationFlightGivesTheMountTheStampOffsetAndTheMarkerInThePlatform) {
  const auto f = fly(Motion{});
  ASSERT_GT(f.views.size(), 500u);
  const auto result = calibrate(camera, f.views, f.drone, f.platform, nominal);
  const auto* s = std::get_if<RigSolution>(&result);
  ASSERT_NE(s, nullptr) << std::get<Refusal>(result).why;
  const Eigen::Quaterniond q_est(s->rig.T_body_cam.linear()), q_true(truth.T_body_cam.linear());
  EXPECT_LT(q_est.angularDistance(q_true) / kDeg, 0.2);
  EXPECT_LT((s->rig.T_body_cam.translation() - truth.T_body_cam.translation()).norm(), 0.005);
  EXPECT_NEAR(s->rig.stamp_offset_s, truth.stamp_offset_s, 0.002);
  EXPECT_LT((s->rig.T_platform_target.translation() - truth.T_platform_target.translation()).norm(),
            0.005);
  const Eigen::Quaterniond p_est(s->rig.T_platform_target.linear()),
      p_true(truth.T_platform_target.linear());
  EXPECT_LT(p_est.angularDistance(p_true) / kDeg, 0.2);
  // The nominal rig leaves the corners pixels off; the estimate, about the corners' noise.
  EXPECT_GT(s->before.reprojection_px, 5);
  EXPECT_LT(s->after.reprojection_px, 0.5);
  EXPECT_LT(s->after.position_cm, 0.5 * s->before.position_cm);
  for (double sigma : s->sigma) EXPECT_TRUE(std::isfinite(sigma));
}

// A camera that is not its file (the focal length 3 % long, the principal point 4 and 3 px off,
// k1 -0.08): with the intrinsics estimated too, they and the rig come out together; the mocap's
// distances fix the focal length that a nearly level marker alone would not.
TEST_F(RigFlight, WithTheIntrinsicsTheCameraAndTheRigComeOutTogether) {
  common::CameraModel seen = camera;
  seen.fx *= 1.03;
  seen.fy *= 1.03;
  seen.cx += 4;
  seen.cy -= 3;
  seen.dist[0] = -0.08;
  const auto f = fly(Motion{}, seen, 24);
  RigOptions o;
  o.intrinsics = true;
  const auto result = calibrate(camera, f.views, f.drone, f.platform, nominal, o);
  const auto* s = std::get_if<RigSolution>(&result);
  ASSERT_NE(s, nullptr) << std::get<Refusal>(result).why;
  EXPECT_NEAR(s->camera.fx / seen.fx, 1, 0.005);
  EXPECT_NEAR(s->camera.fy / seen.fy, 1, 0.005);
  EXPECT_NEAR(s->camera.cx, seen.cx, 1.0);
  EXPECT_NEAR(s->camera.cy, seen.cy, 1.0);
  EXPECT_NEAR(s->camera.dist[0], seen.dist[0], 0.01);
  EXPECT_EQ(s->camera.dist[1], camera.dist[1]);  // k2 is kept
  EXPECT_LT(Eigen::Quaterniond(s->rig.T_body_cam.linear())
                    .angularDistance(Eigen::Quaterniond(truth.T_body_cam.linear())) /
                kDeg,
            0.2);
  EXPECT_LT((s->rig.T_body_cam.translation() - truth.T_body_cam.translation()).norm(), 0.005);
  EXPECT_LT(s->after.reprojection_px, 0.5);
  // Without them, the rig takes up what the file gets wrong, and fits worse.
  const auto rig_only = calibrate(camera, f.views, f.drone, f.platform, nominal);
  const auto* r = std::get_if<RigSolution>(&rig_only);
  ASSERT_NE(r, nullptr) << std::get<Refusal>(rig_only).why;
  EXPECT_GT(r->after.reprojection_px, s->after.reprojection_px);
}

// Without a turn, only the drone's tilts tell the camera's offset in the body from the
// marker's in the platform (the one turns with the drone, the other does not): the half degree
// of a calm hover is not enough. (Three degrees of tilt settle them to 1.5 mm.)
TEST_F(RigFlight, AFlightThatNeverTurnsIsRefusedForTheOffsets) {
  Motion m;
  m.yaw = [](double) { return 0.2; };
  m.tilt_rad = 0.5 * kDeg;
  const auto f = fly(m);
  const auto result = calibrate(camera, f.views, f.drone, f.platform, nominal);
  const auto* r = std::get_if<Refusal>(&result);
  ASSERT_NE(r, nullptr);
  EXPECT_NE(r->why.find("turn the drone (yaw) over the marker"), std::string::npos) << r->why;
}

TEST_F(RigFlight, AHoverThatNeverMovesIsRefusedForTheStampOffset) {
  Motion m;
  m.height = [](double) { return 0.8; };
  m.yaw = [](double) { return 0.2; };
  m.side = [](double) { return Eigen::Vector2d(0.02, 0.01); };
  m.tilt_rad = 0;
  const auto f = fly(m, 8);
  const auto result = calibrate(camera, f.views, f.drone, f.platform, nominal);
  const auto* r = std::get_if<Refusal>(&result);
  ASSERT_NE(r, nullptr);
  EXPECT_NE(r->why.find("the stamp offset: move while the marker is in view"), std::string::npos)
      << r->why;
}

TEST_F(RigFlight, NoPlatformBodyOrNoDetectionIsRefusedSayingWhat) {
  const auto f = fly(Motion{}, 4);
  const PoseTrack none;
  const auto no_platform = calibrate(camera, f.views, f.drone, none, nominal);
  ASSERT_TRUE(std::holds_alternative<Refusal>(no_platform));
  EXPECT_NE(std::get<Refusal>(no_platform).why.find("no mocap of the platform's body"),
            std::string::npos);
  const auto no_views = calibrate(camera, {}, f.drone, f.platform, nominal);
  ASSERT_TRUE(std::holds_alternative<Refusal>(no_views));
  EXPECT_NE(std::get<Refusal>(no_views).why.find("no image with the marker detected"),
            std::string::npos);
  // Views from before the mocap began: none has its poses.
  auto early = f.views;
  for (auto& v : early) v.stamp_ns -= 60'000'000'000;
  const auto untracked = calibrate(camera, early, f.drone, f.platform, nominal);
  ASSERT_TRUE(std::holds_alternative<Refusal>(untracked));
  EXPECT_NE(std::get<Refusal>(untracked).why.find(
                "0 image(s) with the marker detected and both bodies tracked"),
            std::string::npos)
      << std::get<Refusal>(untracked).why;
}

TEST(PoseTrack, InterpolatesBetweenSamplesAndNotAcrossAGap) {
  PoseTrack track(100'000'000);
  track.add(0, pose(Eigen::Vector3d(0, 0, 0), Eigen::Matrix3d::Identity()));
  track.add(50'000'000, pose(Eigen::Vector3d(1, 0, 0), rpy(0, 0, 0.2)));
  track.add(400'000'000, pose(Eigen::Vector3d(2, 0, 0), Eigen::Matrix3d::Identity()));
  track.sort();
  const auto mid = track.at(25'000'000);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(mid->linear()).angle(), 0.1, 1e-9);
  EXPECT_FALSE(track.at(200'000'000));  // 350 ms between samples
  EXPECT_FALSE(track.at(-1));
  EXPECT_FALSE(track.at(400'000'001));
  EXPECT_TRUE(track.at(400'000'000));
}

}  // namespace
}  // namespace alight::ground_station::rig
