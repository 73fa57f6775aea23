// The simulator's pure parts: the airframe's physics against closed forms, contact and riding
// on the platform, the vehicle's route, the camera's blur and effects, scenario loading and
// its errors, and the world's determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "common/camera_config.hpp"
#include "common/quaternion.hpp"
#include "sim/world.hpp"

namespace alight::sim {
namespace {

constexpr double kDt = 0.001;

std::array<double, 4> hover_thrust(const QuadrotorParams& p) {
  const double f = p.mass_kg * p.gravity / 4;
  return {f, f, f, f};
}

QuadrotorState airborne(double z = -1.0) {
  QuadrotorState s;
  s.p = Eigen::Vector3d(0, 0, z);
  return s;
}

TEST(Quadrotor, FreeFallWithMotorsOffFollowsGravityAndDrag) {
  QuadrotorParams p;
  p.drag.setZero();
  Quadrotor q(p, airborne(-10));
  for (int i = 0; i < 500; ++i) q.step({0, 0, 0, 0}, kDt, Surface{});
  // z(t) = z0 + g t^2 / 2 after 0.5 s, exactly for RK4 on a constant acceleration.
  EXPECT_NEAR(q.state().p.z(), -10 + 0.5 * p.gravity * 0.25, 1e-9);
  EXPECT_NEAR(q.state().v.z(), p.gravity * 0.5, 1e-9);
  // An accelerometer in free fall reads nothing.
  EXPECT_LT(q.specific_force().norm(), 1e-9);
}

TEST(Quadrotor, HoverThrustHoldsItAndTheAccelerometerReadsMinusG) {
  QuadrotorParams p;
  QuadrotorState s = airborne();
  s.motor_n = hover_thrust(p);
  Quadrotor q(p, s);
  for (int i = 0; i < 2000; ++i) q.step(hover_thrust(p), kDt, Surface{});
  EXPECT_LT((q.state().p - Eigen::Vector3d(0, 0, -1)).norm(), 1e-9);
  EXPECT_LT((q.specific_force() - Eigen::Vector3d(0, 0, -p.gravity)).norm(), 1e-9);
}

TEST(Quadrotor, MotorsLagTheirCommandWithTheConfiguredTimeConstant) {
  QuadrotorParams p;
  Quadrotor q(p, airborne(-50));
  const int n = static_cast<int>(std::lround(p.motor_tau_s / kDt));
  for (int i = 0; i < n; ++i) q.step({1, 1, 1, 1}, kDt, Surface{});
  EXPECT_NEAR(q.state().motor_n[0], 1 - std::exp(-1.0), 1e-4);  // 63 % after one tau
  for (int i = 0; i < 2000; ++i) q.step({9, 9, 9, 9}, kDt, Surface{});
  EXPECT_NEAR(q.state().motor_n[0], p.max_motor_n, 1e-9);  // saturated at the motor's maximum
}

TEST(Quadrotor, TorquesFromMotorDifferencesHaveTheMixersSigns) {
  // The mixer in drone_app assumes: front-left, front-right, rear-right, rear-left, and
  // tau_x = a (f0 - f1 - f2 + f3), tau_y = a (f0 + f1 - f2 - f3), tau_z = k (f0 - f1 + f2 - f3).
  QuadrotorParams p;
  const double h = p.mass_kg * p.gravity / 4, d = 0.05;
  const std::array<std::array<double, 4>, 3> cmds{{{h + d, h - d, h - d, h + d},    // +roll
                                                    {h + d, h + d, h - d, h - d},    // +pitch
                                                    {h + d, h - d, h + d, h - d}}};  // +yaw
  for (int axis = 0; axis < 3; ++axis) {
    QuadrotorState s = airborne(-50);
    s.motor_n = cmds[axis];
    Quadrotor q(p, s);
    for (int i = 0; i < 20; ++i) q.step(cmds[axis], kDt, Surface{});
    const Eigen::Vector3d w = q.state().w;
    EXPECT_GT(w[axis], 0) << "axis " << axis;
    EXPECT_GT(std::abs(w[axis]), 20 * std::abs(w[(axis + 1) % 3])) << "axis " << axis;
  }
}

TEST(Quadrotor, RestsOnTheFloorUntilTheThrustLiftsIt) {
  QuadrotorParams p;
  Quadrotor q(p);
  for (int i = 0; i < 500; ++i) q.step({0.5, 0.5, 0.5, 0.5}, kDt, Surface{});  // under the weight
  EXPECT_TRUE(q.resting());
  EXPECT_DOUBLE_EQ(q.state().p.z(), 0);
  for (int i = 0; i < 500; ++i) q.step({1.5, 1.5, 1.5, 1.5}, kDt, Surface{});
  EXPECT_FALSE(q.resting());
  EXPECT_LT(q.state().p.z(), -0.05);
}

TEST(Quadrotor, TouchesDownOnAMovingPlatformAndRidesWithIt) {
  QuadrotorParams p;
  p.drag.setZero();
  Quadrotor q(p, airborne(-0.4));
  Surface plate;
  plate.z = -0.2;
  plate.v = Eigen::Vector3d(0.15, 0, 0);
  plate.platform = true;
  ContactEvent touch;
  int steps = 0;
  while (!touch.touched_down && steps++ < 2000) touch = q.step({0, 0, 0, 0}, kDt, plate);
  ASSERT_TRUE(touch.touched_down);
  EXPECT_TRUE(touch.on_platform);
  EXPECT_NEAR(touch.velocity.z(), std::sqrt(2 * p.gravity * 0.2), 0.05);  // dropped from 0.2 m
  const double x0 = q.state().p.x();
  for (int i = 0; i < 1000; ++i) q.step({0, 0, 0, 0}, kDt, plate);
  EXPECT_NEAR(q.state().p.x() - x0, 0.15, 1e-9);
  EXPECT_DOUBLE_EQ(q.state().p.z(), -0.2);
}

TEST(Imu, NoiseAndBiasAreSeededAndOfTheConfiguredSize) {
  ImuParams p;
  ImuModel a(p, 3), b(p, 3), c(p, 4);
  Eigen::Vector3d ga, aa, gb, ab, gc, ac;
  double sum = 0, sum2 = 0;
  const int n = 5000;
  for (int i = 0; i < n; ++i) {
    a.sample(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -9.81), 0.005, ga, aa);
    b.sample(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -9.81), 0.005, gb, ab);
    c.sample(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -9.81), 0.005, gc, ac);
    EXPECT_EQ(ga, gb);
    sum += ga.x();
    sum2 += ga.x() * ga.x();
  }
  EXPECT_NE(ga, gc);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sd, p.gyro_noise_rad_s, 0.3 * p.gyro_noise_rad_s + 0.002);  // noise plus the bias walk
  EXPECT_LT(std::abs(mean), 5 * p.gyro_bias_rad_s);
}

TEST(GroundVehicle, DrivesItsSegmentsAndStopsAfterTheLast) {
  VehicleParams p;
  p.start = Eigen::Vector3d(1, 2, 0);
  p.max_accel_mps2 = 100;  // instant speed changes, for closed forms
  p.segments = {{10, 0.15, 0}, {5, 0.15, M_PI / 2 / 5}};
  GroundVehicle v(p);
  for (int i = 0; i < 10000; ++i) v.step(kDt);
  EXPECT_NEAR(v.state().xy.x(), 2.5, 1e-6);
  EXPECT_NEAR(v.state().xy.y(), 2, 1e-9);
  for (int i = 0; i < 5000; ++i) v.step(kDt);
  // A quarter circle of radius v / w = 0.15 * 5 / (pi / 2).
  const double r = 0.15 / (M_PI / 2 / 5);
  EXPECT_NEAR(v.state().xy.x(), 2.5 + r, 1e-4);
  EXPECT_NEAR(v.state().xy.y(), 2 + r, 1e-4);
  EXPECT_NEAR(v.state().psi, M_PI / 2, 1e-9);
  for (int i = 0; i < 2000; ++i) v.step(kDt);
  EXPECT_DOUBLE_EQ(v.state().speed, 0);
  EXPECT_TRUE(v.over_plate(v.state().xy + Eigen::Vector2d(0.29, 0)));
  EXPECT_FALSE(v.over_plate(v.state().xy + Eigen::Vector2d(0.31, 0)));
}

// A route that combines them all: a start from rest at the speed limit's pace, a left turn, a
// stop that keeps turning, a right turn driven in reverse, then the end. The heading sums the
// turns, the speed never changes faster than max_accel_mps2, and the stop holds still.
TEST(GroundVehicle, AccelerationsStopsAndTurnsOfEitherSignCombine) {
  VehicleParams p;
  p.max_accel_mps2 = 0.5;
  // From rest (the first segment's speed is the start's), then: 0-4 s straight at 0.3 m/s,
  // 4-7 s turning left, 7-10 s stopped and turning, 10-14 s backing and turning right.
  p.segments = {{0.0001, 0, 0}, {4, 0.3, 0}, {3, 0.3, 0.2}, {3, 0, 0.2}, {4, -0.2, -0.2}};
  GroundVehicle v(p);
  double last_speed = v.state().speed, most_change = 0;
  Eigen::Vector2d stopped_at = Eigen::Vector2d::Zero(), backing_from = Eigen::Vector2d::Zero();
  for (int i = 1; i <= 16000; ++i) {
    v.step(kDt);
    most_change = std::max(most_change, std::abs(v.state().speed - last_speed) / kDt);
    last_speed = v.state().speed;
    if (i == 6000) {
      EXPECT_NEAR(v.state().speed, 0.3, 1e-9);  // reached 0.6 s after the start
    }
    if (i == 8000) {
      EXPECT_NEAR(v.state().speed, 0, 1e-9);  // down 0.6 s after the stop began
      stopped_at = v.state().xy;
    }
    if (i == 9500) {
      EXPECT_EQ(v.state().xy, stopped_at) << "the stop moved";
    }
    if (i == 12000) backing_from = v.state().xy;
    if (i == 12001) {
      const Eigen::Vector2d along(std::cos(v.state().psi), std::sin(v.state().psi));
      EXPECT_LT((v.state().xy - backing_from).dot(along), 0) << "not driving backwards";
    }
  }
  EXPECT_LE(most_change, p.max_accel_mps2 + 1e-6);
  EXPECT_NEAR(v.state().psi, 0.2 * 6 - 0.2 * 4, 1e-6);
  EXPECT_NEAR(v.state().speed, 0, 1e-9);  // the route over
}

TEST(GroundVehicle, TargetFrameHasXAlongTheHeadingAndZUp) {
  VehicleParams p;
  p.start = Eigen::Vector3d(0, 0, 0.3);
  GroundVehicle v(p);
  const auto T = v.T_world_target();
  EXPECT_LT((T.linear().col(0) - Eigen::Vector3d(std::cos(0.3), std::sin(0.3), 0)).norm(), 1e-12);
  EXPECT_LT((T.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_NEAR(T.linear().determinant(), 1, 1e-12);
  EXPECT_DOUBLE_EQ(T.translation().z(), -0.2);
}

struct CameraFixture : ::testing::Test {
  common::CameraModel camera = common::load_camera_model(common::config_path("camera_ardrone2_bottom.yaml"));
  common::MarkerLayout layout = common::load_marker_layout(common::config_path("marker_earuco.yaml"));
};

double sharpness(const cv::Mat& img) {
  cv::Mat lap;
  cv::Laplacian(img, lap, CV_64F);
  cv::Scalar mean, sd;
  cv::meanStdDev(lap, mean, sd);
  return sd[0];
}

TEST_F(CameraFixture, MotionDuringTheExposureBlursTheImage) {
  CameraSimParams p;
  p.noise_sigma = 0;
  CameraSim cam(camera, layout, p, 1);
  const auto still = camera_above_target(1.0);
  std::vector<Eigen::Isometry3d> moving;
  for (int i = 0; i <= 8; ++i) moving.push_back(camera_above_target(1.0, 0.004 * i));  // 3.2 cm in one exposure
  EXPECT_EQ(cam.subframes_for(still, still), 1);
  EXPECT_EQ(cam.subframes_for(moving.front(), moving.back()), p.max_blur_subframes);
  const cv::Mat sharp = cam.capture({still}, 0), blurred = cam.capture(moving, 0);
  EXPECT_LT(sharpness(blurred), 0.7 * sharpness(sharp));
}

// The distortion map is built once a supersampling and kept. One renderer drawing many
// poses at two supersamplings gives, frame for frame, what a fresh renderer (building its map
// for that one frame, as every frame did before) gives; and the lens does bend the image.
TEST_F(CameraFixture, ADistortedCamerasKeptMapDrawsWhatAFreshOneDraws) {
  common::CameraModel wide = camera;
  wide.dist = {-0.25, 0.08, 0.001, -0.0005, 0};
  const MarkerRenderer kept(wide, layout);
  RenderOptions o;
  for (int k = 0; k < 4; ++k) {
    o.supersample = k % 2 ? 3 : 2;
    const auto T = camera_above_target(0.8 + 0.2 * k, 0.1 * std::sin(k), 0.1 * std::cos(k), k);
    std::mt19937 a(k), b(k);
    const cv::Mat got = kept.render(T, o, a);
    const cv::Mat fresh = MarkerRenderer(wide, layout).render(T, o, b);
    EXPECT_EQ(cv::norm(got, fresh, cv::NORM_L1), 0.0) << k;
  }
  std::mt19937 a(1), b(1);
  const auto T = camera_above_target(0.6, 0.15, 0.1);
  const cv::Mat bent = kept.render(T, o, a), straight = MarkerRenderer(camera, layout).render(T, o, b);
  EXPECT_GT(cv::norm(bent, straight, cv::NORM_L1) / bent.total(), 1.0) << "the lens did not change the image";
}

// The camera's fast path (expose) draws what the old one (render at 2x for each subframe)
// drew: under 1 grey level apart on average, from 0.3 to 4 m, tilted and turned, through the
// shipped lens and a distorted one, sharp and smeared. The old path cannot draw where a
// distorted pixel's ray leaves its undistorted image (it shows the background there), so
// those pixels are left out.
TEST_F(CameraFixture, TheFastExposureDrawsWhatTheReferenceDraws) {
  common::CameraModel wide = camera;
  wide.dist = {-0.25, 0.08, 0.001, -0.0005, 0};
  for (const auto* cam : {&camera, &wide}) {
    CameraSimParams p;
    p.noise_sigma = 0;
    CameraSimParams q = p;
    q.reference_render = true;
    CameraSim fast(*cam, layout, p, 1), reference(*cam, layout, q, 1);
    cv::Mat drawable(cam->height, cam->width, CV_8UC1, cv::Scalar(255));
    for (int v = 0; v < cam->height; ++v) {
      for (int u = 0; u < cam->width; ++u) {
        const Eigen::Vector2d n = cam->undistort({u, v});
        const double x = cam->fx * n.x() + cam->cx, y = cam->fy * n.y() + cam->cy;
        if (x < 1 || y < 1 || x > cam->width - 2 || y > cam->height - 2) drawable.at<uint8_t>(v, u) = 0;
      }
    }
    for (double h : {0.3, 0.5, 0.8, 1.2, 2.0, 3.0, 4.0}) {
      const auto T = camera_above_target(h, 0.03, -0.02, 0.4, 0.1, -0.05);
      std::vector<Eigen::Isometry3d> smeared;
      for (int i = 0; i <= 8; ++i) smeared.push_back(camera_above_target(h, 0.03 + 0.002 * i, -0.02, 0.4, 0.1, -0.05));
      for (const auto& poses : {std::vector<Eigen::Isometry3d>{T}, smeared}) {
        cv::Mat diff;
        cv::absdiff(fast.capture(poses, 0), reference.capture(poses, 0), diff);
        EXPECT_LT(cv::mean(diff, drawable)[0], 1.0)
            << "at " << h << " m, " << (cam == &wide ? "distorted" : "pinhole") << ", " << poses.size() << " poses";
      }
    }
  }
}

// The camera draws its rows, and their noise, on OpenCV's threads: the image is the same bit
// for bit on one thread as on several, sharp or smeared, through a rolling shutter's bands,
// with the floor in view or covered, with read and photon noise.
TEST_F(CameraFixture, TheImageIsTheSameOnOneThreadAsOnSeveral) {
  CameraSimParams p;
  p.noise_sigma = 3;
  p.shot_noise = 0.5;
  CameraSimParams rolling = p;
  rolling.readout_s = 0.012;
  const int threads = cv::getNumThreads();
  for (const auto& params : {p, rolling}) {
    for (double h : {0.25, 1.2, 3.0}) {
      std::vector<Eigen::Isometry3d> smeared;
      for (int i = 0; i <= 20; ++i)
        smeared.push_back(camera_above_target(h, 0.03 + 0.002 * i, -0.02, 0.4 + 0.01 * i, 0.1));
      CameraSim one(camera, layout, params, 7), several(camera, layout, params, 7);
      cv::setNumThreads(1);
      const cv::Mat serial = one.capture(smeared, 0);
      cv::setNumThreads(std::max(threads, 4));
      const cv::Mat parallel = several.capture(smeared, 0);
      cv::setNumThreads(threads);
      EXPECT_EQ(cv::norm(serial, parallel, cv::NORM_INF), 0.0)
          << "at " << h << " m, " << (params.readout_s > 0 ? "rolling" : "global") << " shutter";
    }
  }
}

// Where the plate covers the whole view the fast path draws no floor; where its edge is in
// view, the floor beyond it is drawn. The plate's edge is stepped in quarter pixels from 3 to
// 1 px inside the image's last column: the columns whose pixel centres lie a pixel or more
// beyond it show the floor the reference draws (a few grey levels apart, the fast floor
// being drawn at half resolution), not the black of a floor left out.
TEST_F(CameraFixture, TheFloorIsDrawnWhereverThePlatesEdgeIsInView) {
  CameraSimParams p;
  p.noise_sigma = 0;
  p.defocus_sigma_px = 0;
  CameraSimParams q = p;
  q.reference_render = true;
  CameraSim fast(camera, layout, p, 1), reference(camera, layout, q, 1);
  const double h = 0.25, half = layout.plate_half_width_m();
  for (double d = -3; d <= -1; d += 0.25) {
    // The edge x = half falls at column u, the rest of the plate over the view.
    const double u = camera.width - 1 + d;
    const auto T = camera_above_target(h, half - h * (u - camera.cx) / camera.fx, 0);
    const int first = static_cast<int>(std::ceil(u + 1 - 1e-9));
    const cv::Rect floor(first, 0, camera.width - first, camera.height);
    cv::Mat diff;
    cv::absdiff(fast.capture({T}, 0)(floor), reference.capture({T}, 0)(floor), diff);
    EXPECT_LT(cv::mean(diff)[0], 10.0) << "edge " << -d << " px inside the last column";
  }
}

// The camera's fast noise is the normal distribution: its moments and the share within one
// and two sigma, and a fresh field at every draw.
TEST(FastGaussianNoise, IsNormalAndFreshAtEveryDraw) {
  std::mt19937 rng(5);
  cv::Mat a(480, 640, CV_32FC1, cv::Scalar(0)), b(480, 640, CV_32FC1, cv::Scalar(0));
  add_fast_gaussian_noise(a, 2.0, rng);
  add_fast_gaussian_noise(b, 2.0, rng);
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  EXPECT_NEAR(mean[0], 0, 0.01);
  EXPECT_NEAR(sd[0], 2.0, 0.01);
  const double n = static_cast<double>(a.total());
  EXPECT_NEAR(cv::countNonZero(cv::abs(a) < 2.0) / n, 0.6827, 0.003);
  EXPECT_NEAR(cv::countNonZero(cv::abs(a) < 4.0) / n, 0.9545, 0.002);
  cv::Mat product = a.mul(b);
  EXPECT_NEAR(cv::mean(product)[0] / 4.0, 0, 0.01) << "two draws are correlated";
  cv::Mat shifted = a(cv::Rect(1, 0, 639, 480)).mul(a(cv::Rect(0, 0, 639, 480)));
  EXPECT_NEAR(cv::mean(shifted)[0] / 4.0, 0, 0.01) << "neighbouring pixels are correlated";
  cv::Mat below = a(cv::Rect(0, 1, 640, 479)).mul(a(cv::Rect(0, 0, 640, 479)));
  EXPECT_NEAR(cv::mean(below)[0] / 4.0, 0, 0.01) << "neighbouring rows are correlated";
}

TEST_F(CameraFixture, OcclusionsExposureChangesAndNoiseApplyOnlyInTheirWindows) {
  CameraSimParams p;
  p.noise_sigma = 0;
  p.defocus_sigma_px = 0;
  p.occlusions.push_back({2.0, 1.0, Eigen::Vector4d(0, 0, 0.5, 1)});
  p.exposure_changes.push_back({5.0, 1.0, 0.5});
  CameraSim cam(camera, layout, p, 1);
  const auto pose = camera_above_target(1.0);
  const cv::Mat before = cam.capture({pose}, 1.0), during = cam.capture({pose}, 2.5), dim = cam.capture({pose}, 5.5);
  const cv::Rect left(0, 0, camera.width / 2, camera.height), right(camera.width / 2, 0, camera.width / 2, camera.height);
  EXPECT_LT(cv::mean(during(left))[0], 50);
  EXPECT_NEAR(cv::mean(during(right))[0], cv::mean(before(right))[0], 1e-9);
  EXPECT_NEAR(cv::mean(dim)[0], 0.5 * cv::mean(before)[0], 1.0);
  p.noise_sigma = 5;
  CameraSim noisy(camera, layout, p, 1);
  cv::Mat diff;
  cv::absdiff(noisy.capture({pose}, 1.0), before, diff);
  EXPECT_GT(cv::mean(diff)[0], 2.0);
}

TEST(Scenario, ShippedScenariosLoadAndBadOnesSayWhatIsWrong) {
  for (const char* name : {"paper_static", "paper_moving", "fast_platform", "blur_dropouts",
                           "turning_platform", "lab_static", "lab_moving", "lab_turning"}) {
    auto cfg = common::Config::from_file(common::config_path(std::string("scenarios/") + name + ".yaml"));
    const auto s = load_scenario(cfg);
    EXPECT_EQ(s.name, name);
    EXPECT_NO_THROW(cfg.check_all_used()) << name;
  }
  auto moving = common::Config::from_file(common::config_path("scenarios/paper_moving.yaml"));
  const auto m = load_scenario(moving);
  EXPECT_TRUE(m.moving_platform);
  ASSERT_EQ(m.vehicle.segments.size(), 1u);
  EXPECT_DOUBLE_EQ(m.vehicle.segments[0].speed_mps, 0.15);
  EXPECT_EQ(m.kf, "kf_paper_moving.yaml");

  auto expect_error = [](const std::string& yaml, const std::string& needle) {
    auto cfg = common::Config::from_string(yaml, "bad.yaml");
    try {
      load_scenario(cfg);
      cfg.check_all_used();
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const common::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("vehicle:\n  segment_duration_s: [1, 2]\n  segment_speed_mps: [0.1]\n  segment_yaw_rate_rps: [0, 0]\n",
               "vehicle.segment_speed_mps");
  expect_error("camera_sim:\n  occlusion_start_s: [1]\n  occlusion_duration_s: [1]\n  occlusion_rect: [0, 0, 1]\n",
               "camera_sim.occlusion_rect");
  expect_error("camera_sim:\n  exposure_s: 0.03\n", "camera_sim.exposure_s");
  expect_error("scenario:\n  duration_s: -5\n", "scenario.duration_s");
  expect_error("airframe:\n  mass_kg: heavy\n", "airframe.mass_kg");
  expect_error("vehicel:\n  start: [0, 0, 0]\n", "vehicel");
  expect_error("scenario:\n  link_latency_s: 0.05\n  link_latency_p99_s: 0.03\n",
               "scenario.link_latency_p99_s");
  expect_error("scenario:\n  answer_loss: 1.5\n", "scenario.answer_loss");
  expect_error("camera_errors:\n  principal_point_px: [4]\n", "camera_errors.principal_point_px");
  expect_error("camera_errors:\n  mount_rotation_deg: [0, 45, 0]\n",
               "camera_errors.mount_rotation_deg");
  expect_error("mocap_sim:\n  platform_body_offset_m: [0.03, 0]\n",
               "mocap_sim.platform_body_offset_m");
  // The lab scenarios carry every error the simulator has; the others none.
  auto lab_cfg = common::Config::from_file(common::config_path("scenarios/lab_moving.yaml"));
  const auto lab = load_scenario(lab_cfg);
  EXPECT_TRUE(lab.camera_errors.any());
  EXPECT_NEAR(lab.camera_errors.mount_rotation_rad.y(), 1.5 * M_PI / 180, 1e-12);
  EXPECT_GT(lab.stamp_offset_s, 0);
  EXPECT_GT(lab.link_latency_p99_s, lab.link_latency_s);
  EXPECT_GT(lab.platform_pivot.offset_m.norm(), 0);
  EXPECT_FALSE(m.camera_errors.any());
  EXPECT_EQ(m.stamp_offset_s, 0);
  EXPECT_EQ(m.answer_loss, 0);
}

TEST(Scenario, EachSeedVariesTheStartAndTheSpeedWithinTheJitters) {
  auto cfg = common::Config::from_file(common::config_path("scenarios/paper_moving.yaml"));
  auto s = load_scenario(cfg);
  double min_speed = 1e9, max_speed = 0;
  for (uint32_t seed = 1; seed <= 50; ++seed) {
    s.seed = seed;
    const auto v = with_seed_variation(s);
    EXPECT_LE((v.drone_start.head<2>() - s.drone_start.head<2>()).cwiseAbs().maxCoeff(), s.start_jitter_m);
    EXPECT_EQ(v.drone_start.z(), s.drone_start.z());
    const double k = v.vehicle.segments[0].speed_mps / s.vehicle.segments[0].speed_mps;
    EXPECT_LE(std::abs(k - 1), s.speed_jitter + 1e-12);
    min_speed = std::min(min_speed, k);
    max_speed = std::max(max_speed, k);
    EXPECT_EQ(with_seed_variation(s).drone_start, v.drone_start);  // pure
  }
  EXPECT_LT(min_speed, 0.95);
  EXPECT_GT(max_speed, 1.05);
  s.start_jitter_m = 0;
  s.speed_jitter = 0;
  EXPECT_EQ(with_seed_variation(s).drone_start, s.drone_start);
}

TEST_F(CameraFixture, TheWorldIsTheSameForTheSameSeed) {
  auto cfg = common::Config::from_file(common::config_path("scenarios/blur_dropouts.yaml"));
  const auto s = load_scenario(cfg);
  const auto mount = common::extrinsics(s.camera_files);
  World a(s, camera, layout, mount), b(s, camera, layout, mount);
  const std::array<double, 4> lift{1.2, 1.2, 1.2, 1.2};
  int samples = 0, frames = 0;
  for (int i = 0; i < 1500; ++i) {
    const auto sa = a.step(lift, kDt), sb = b.step(lift, kDt);
    ASSERT_EQ(sa.drone_mocap.has_value(), sb.drone_mocap.has_value());
    if (sa.drone_mocap) {
      EXPECT_EQ(sa.drone_mocap->p, sb.drone_mocap->p);
      ++samples;
    }
    if (a.camera_due()) {
      ASSERT_TRUE(b.camera_due());
      const auto fa = a.capture(), fb = b.capture();
      EXPECT_EQ(cv::norm(fa.image, fb.image, cv::NORM_INF), 0);
      EXPECT_NEAR(fa.capture_time_s, a.time() - s.camera.exposure_s / 2, 1e-12);
      ++frames;
    }
  }
  EXPECT_EQ(a.drone().state().p, b.drone().state().p);
  EXPECT_NEAR(frames, 90, 1);  // 60 Hz for 1.5 s
  EXPECT_GT(samples, 150);     // 120 Hz, less what the dropouts took
  EXPECT_LT(a.drone().state().p.z(), -0.1);  // it lifted off
}

}  // namespace
}  // namespace alight::sim
