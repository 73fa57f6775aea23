// A real lab's errors where they act: the true camera and mount against the files, the mocap
// rigid bodies' origins, the images' stamps, and the link's delays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "common/camera_config.hpp"
#include "common/quaternion.hpp"
#include "sim/marker_renderer.hpp"
#include "sim/wind.hpp"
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

// A steady wind carries a hovering drone along with it: its drag acts on the airspeed, so the
// drone drifts until it moves with the air.
TEST(Wind, ASteadyWindCarriesAHoveringDroneAtItsSpeed) {
  const QuadrotorParams p;
  QuadrotorState start;
  start.p = {0, 0, -2};
  Quadrotor q(p, start);
  const double f = p.mass_kg * p.gravity / 4;
  start.motor_n = {f, f, f, f};
  q = Quadrotor(p, start);
  Air air;
  air.wind = {0.5, -0.2, 0};
  for (int i = 0; i < 20000; ++i)
    q.step({f, f, f, f}, 0.001, Surface{}, air);  // 20 s, 7 drag time constants
  EXPECT_NEAR(q.state().v.x(), 0.5, 0.005);
  EXPECT_NEAR(q.state().v.y(), -0.2, 0.005);
  EXPECT_NEAR(q.state().v.z(), 0, 0.005);
}

// Gusts: each horizontal axis spreads by sigma about the mean, a third of it vertically, and
// forgets itself over tau (correlation e^-1 one tau apart); the same seed, the same wind.
TEST(Wind, GustsHaveTheirSpreadAndTheirTimeConstant) {
  WindParams w;
  w.mean_mps = {0.3, 0, 0};
  w.gust_sigma_mps = 0.3;
  w.gust_tau_s = 1.0;
  Wind a(w, 5), b(w, 5);
  constexpr double kStep = 0.01;
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 200000; ++i) {
    v.push_back(a.step(kStep));
    ASSERT_EQ(v.back(), b.step(kStep));
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), var = Eigen::Vector3d::Zero();
  for (const auto& x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (const auto& x : v) var += (x - mean).cwiseAbs2();
  var /= static_cast<double>(v.size());
  EXPECT_NEAR(mean.x(), 0.3, 0.03);
  EXPECT_NEAR(std::sqrt(var.x()), 0.3, 0.03);
  EXPECT_NEAR(std::sqrt(var.y()), 0.3, 0.03);
  EXPECT_NEAR(std::sqrt(var.z()), 0.1, 0.01);
  const size_t lag = static_cast<size_t>(w.gust_tau_s / kStep);
  double c = 0;
  for (size_t i = 0; i + lag < v.size(); ++i)
    c += (v[i].y() - mean.y()) * (v[i + lag].y() - mean.y());
  c /= static_cast<double>(v.size() - lag) * var.y();
  EXPECT_NEAR(c, std::exp(-1.0), 0.05);
  WindParams steady;
  steady.mean_mps = {0.2, 0.1, 0};
  EXPECT_EQ(Wind(steady, 1).step(kStep), steady.mean_mps);
}

TEST(GroundEffect, CheesemanBennettNearTheSurfaceAndNoneFarFromIt) {
  EXPECT_NEAR(ground_effect_gain(0.1, 0.1), 1 / (1 - 0.0625), 1e-12);
  EXPECT_NEAR(ground_effect_gain(2.0, 0.1), 1.0, 2e-4);
  EXPECT_NEAR(ground_effect_gain(0.0, 0.1), 4.0 / 3, 1e-12);  // held below half a radius
  EXPECT_EQ(ground_effect_gain(0.05, 0), 1.0);
}

// A plate on a suspension rocks: its normal swings by up to the amplitude about each axis,
// at the frequency asked for, about its centre, and its mocap attitude rocks with it.
TEST(PlateBobbing, ThePlateRocksAboutItsCentreByTheAmplitude) {
  VehicleParams p;
  p.start = {0.5, -0.5, 0.3};
  p.bob_amplitude_rad = 1 * kDeg;
  p.bob_frequency_hz = 2;
  GroundVehicle v(p);
  double most = 0;
  for (int i = 0; i < 5000; ++i) {
    v.step(0.001);
    const Eigen::Isometry3d T = v.T_world_target();
    const double tilt = std::acos(std::clamp(-T.linear().col(2).z(), -1.0, 1.0));
    most = std::max(most, tilt);
    EXPECT_LE(std::abs(v.state().roll), 1 * kDeg + 1e-12);
    EXPECT_EQ(T.translation(), v.state().plate_centre(p.plate_height_m));
    // The mocap's attitude (z down) is the target frame's turned over.
    EXPECT_NEAR((v.plate_attitude() * Eigen::Vector3d::UnitZ() + T.linear().col(2)).norm(), 0,
                1e-12);
    EXPECT_NEAR(common::yaw_of(v.plate_attitude()), 0.3, 0.02);
  }
  EXPECT_GT(most, 1 * kDeg);
  EXPECT_LT(most, std::sqrt(2.0) * kDeg + 1e-9);
  // Its roll comes back after one period.
  GroundVehicle w(p);
  for (int i = 0; i < 125; ++i) w.step(0.001);
  const double quarter = w.state().roll;
  for (int i = 0; i < 500; ++i) w.step(0.001);
  EXPECT_NEAR(w.state().roll, quarter, 1e-9);
  EXPECT_NEAR(quarter, 1 * kDeg, 1e-9);  // a quarter period in: the top of the swing
  VehicleParams level = p;
  level.bob_amplitude_rad = 0;
  GroundVehicle still(level);
  still.step(0.01);
  EXPECT_EQ(still.T_world_target().linear().col(2), Eigen::Vector3d(0, 0, -1));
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
  // A camera without noise or defocus: what the tests below add is all there is.
  static CameraSimParams sharp() {
    CameraSimParams p;
    p.noise_sigma = 0;
    p.defocus_sigma_px = 0;
    return p;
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

// With the ground effect, motors at 80 % of the hover thrust lift the drone off the floor, and
// it settles where the gain makes up the rest (1.25: 5.6 cm for 10 cm rotors); without, it
// stays on the floor.
TEST_F(WorldFixture, TheGroundEffectHoldsADroneUpOnLessThrustNearTheFloor) {
  Scenario s = quiet();
  s.drone_start = {2, 2, 0};  // on the floor, away from the plate
  const double f = 0.8 * s.airframe.mass_kg * s.airframe.gravity / 4;
  World without(s, camera, layout, mount);
  s.ground_effect = true;
  World with(s, camera, layout, mount);
  for (int i = 0; i < 15000; ++i) {  // 15 s: the drag damps the bounce over seconds
    without.step({f, f, f, f}, 0.001);
    with.step({f, f, f, f}, 0.001);
  }
  EXPECT_TRUE(without.drone().resting());
  EXPECT_FALSE(with.drone().resting());
  EXPECT_NEAR(-with.drone().state().p.z(), 0.1 / (4 * std::sqrt(0.2)), 0.01);
}

// Vignetting darkens the corners by its share, a light gradient brightens the side towards the
// light and darkens the other; the centre keeps its brightness.
TEST_F(WorldFixture, VignettingAndALightGradientShadeTheImage) {
  CameraSimParams plain = sharp();
  CameraSimParams shaded = plain;
  shaded.vignetting = 0.3;
  shaded.light_gradient = 0.2;
  shaded.light_angle_rad = 0;  // from the right
  CameraSim a(camera, layout, plain, 1), b(camera, layout, shaded, 1);
  // Over the floor, 2 m from the plate: grey everywhere.
  const auto T = camera_above_target(1.0, 2.0, 0);
  cv::Mat flat, lit;
  a.capture({T}, 0).convertTo(flat, CV_32F);
  b.capture({T}, 0).convertTo(lit, CV_32F);
  ASSERT_GT(cv::mean(flat)[0], 60);
  // Over a few pixels, so that the rounding to grey levels averages out.
  auto ratio = [&](int u, int v) {
    const cv::Rect patch = cv::Rect(u - 1, v - 1, 3, 3) & cv::Rect(0, 0, flat.cols, flat.rows);
    return cv::sum(lit(patch))[0] / cv::sum(flat(patch))[0];
  };
  const int w = camera.width, h = camera.height;
  const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0, corner = std::hypot(cx, cy);
  EXPECT_NEAR(ratio(w / 2, h / 2), 1.0, 0.01);
  // The right edge's middle: 1 - 0.3 (cx/corner)^2, times 1 + 0.2 cx/corner; the left's, 1 - 0.2.
  const double edge = cx / corner;
  EXPECT_NEAR(ratio(w - 1, h / 2), (1 - 0.3 * edge * edge) * (1 + 0.2 * edge), 0.01);
  EXPECT_NEAR(ratio(0, h / 2), (1 - 0.3 * edge * edge) * (1 - 0.2 * edge), 0.01);
  // The top right corner: the whole of the vignetting, and the gradient of the right edge.
  EXPECT_NEAR(ratio(w - 1, 0), (1 - 0.3) * (1 + 0.2 * edge), 0.02);
}

// Shot noise grows with the light: a bright pixel's spread is sqrt(read^2 + k value), a dark
// one's nearly the read noise alone.
TEST_F(WorldFixture, ShotNoiseGrowsWithTheLight) {
  CameraSimParams clean = sharp();
  CameraSimParams noisy = clean;
  noisy.noise_sigma = 2;
  noisy.shot_noise = 0.5;
  CameraSim truth(camera, layout, clean, 1), cam(camera, layout, noisy, 1);
  const auto T = camera_above_target(0.6);  // the marker's black and white cells
  cv::Mat ideal;
  truth.capture({T}, 0).convertTo(ideal, CV_32F);
  double bright = 0, dark = 0;
  int nb = 0, nd = 0;
  double bright_level = 0, dark_level = 0;
  for (int k = 0; k < 8; ++k) {
    cv::Mat img;
    cam.capture({T}, 0).convertTo(img, CV_32F);
    for (int v = 0; v < ideal.rows; ++v) {
      for (int u = 0; u < ideal.cols; ++u) {
        const float x = ideal.at<float>(v, u), d = img.at<float>(v, u) - x;
        if (x > 200 && x < 220) {
          bright += d * d;
          bright_level += x;
          ++nb;
        } else if (x > 15 && x < 30) {
          dark += d * d;
          dark_level += x;
          ++nd;
        }
      }
    }
  }
  ASSERT_GT(nb, 1000);
  ASSERT_GT(nd, 1000);
  // Rounding to grey levels adds 1/12 to each variance.
  EXPECT_NEAR(std::sqrt(bright / nb), std::sqrt(4 + 0.5 * bright_level / nb + 1.0 / 12), 0.4);
  EXPECT_NEAR(std::sqrt(dark / nd), std::sqrt(4 + 0.5 * dark_level / nd + 1.0 / 12), 0.3);
}

// A rolling shutter reads the rows out one after another: over a camera sliding sideways at
// 1 m/s, 0.5 m above the plate, the plate's straight edge leans by f v dt / h pixels between a
// row near the top and one near the bottom (dt: the readout between their bands); with a
// global shutter it stands straight.
TEST_F(WorldFixture, ARollingShutterLeansAnEdgeByTheMotionOverTheReadout) {
  const double h = 0.5, v = 1.0, half = layout.plate_half_width_m();
  auto lean_px = [&](double readout_s) {
    CameraSimParams p = sharp();
    p.exposure_s = 0.001;
    p.readout_s = readout_s;
    CameraSim cam(camera, layout, p, 1);
    // The world's poses at 1 kHz over the first row's opening to the last row's closing;
    // the camera starts over the plate's left edge.
    std::vector<Eigen::Isometry3d> poses;
    const int n = static_cast<int>(std::lround((p.exposure_s + readout_s) * 1000));
    for (int i = 0; i <= n; ++i) poses.push_back(camera_above_target(h, -half + v * i * 0.001, 0));
    const cv::Mat img = cam.capture(poses, 0);
    // Where the row crosses from the floor (about 105) to the plate's white margin (235).
    auto edge = [&](int row) {
      for (int u = 1; u < img.cols; ++u) {
        const double a = img.at<uint8_t>(row, u - 1), b = img.at<uint8_t>(row, u);
        if (a < 170 && b >= 170) return u - 1 + (170 - a) / (b - a);
      }
      return -1.0;
    };
    const double top = edge(10), bottom = edge(230);
    EXPECT_GT(top, 0);
    EXPECT_GT(bottom, 0);
    return top - bottom;
  };
  EXPECT_NEAR(lean_px(0), 0, 0.5);
  // 12 bands over 12 ms: rows 10 and 230 are in the first and the last, 11 ms apart.
  EXPECT_NEAR(lean_px(0.012), camera.fx * v * 0.011 / h, 1.0);
}

// And the floor beside the plate is read out band by band too: its top rows match the view at
// the start of the readout, its bottom rows the view at the end.
TEST_F(WorldFixture, ARollingShutterReadsTheFloorOutBandByBand) {
  const double h = 0.5, v = 1.0, half = layout.plate_half_width_m();
  CameraSimParams p = sharp();
  p.exposure_s = 0.001;
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i <= 13; ++i) poses.push_back(camera_above_target(h, -half + v * i * 0.001, 0));
  CameraSim sharp(camera, layout, p, 1);
  p.readout_s = 0.012;
  CameraSim rolling(camera, layout, p, 1);
  cv::Mat img;
  rolling.capture(poses, 0).convertTo(img, CV_32F);
  // The instant whose global-shutter view the rows [row0, row1) of the floor (the image's left
  // third, the plate being on the right) look most like.
  auto instant = [&](int row0, int row1) {
    int best = -1;
    double best_diff = 1e9;
    for (int i = 0; i < static_cast<int>(poses.size()); ++i) {
      cv::Mat ref;
      sharp.capture({poses[static_cast<size_t>(i)]}, 0).convertTo(ref, CV_32F);
      const cv::Rect floor(0, row0, img.cols / 3, row1 - row0);
      const double diff = cv::norm(img(floor), ref(floor), cv::NORM_L1) / floor.area();
      if (diff < best_diff) {
        best_diff = diff;
        best = i;
      }
    }
    return best;
  };
  // The first band opens at 0.5 ms, the last at 11.5 ms (each for 1 ms).
  EXPECT_LE(instant(0, 20), 2);
  EXPECT_GE(instant(220, 240), 11);
}

// The airframe's vibration shakes the image by its RMS on each axis at its frequency; the
// truth does not shake.
TEST_F(WorldFixture, VibrationShakesTheImageByItsRms) {
  Scenario s = quiet();
  s.camera.vibration_px = 2.0;
  s.camera.vibration_hz = 30;
  s.camera.rate_hz = 1;
  World w(s, camera, layout, mount);  // resting on the floor
  common::CameraModel truth_camera = camera;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int i = 0; i < 3000; ++i) {
    w.step({0, 0, 0, 0}, 0.001);
    // A point half a metre in front of the lens, fixed in the world (in the target frame).
    const Eigen::Vector3d point = w.T_cam_target().inverse() * Eigen::Vector3d(0.05, 0.03, 0.5);
    const Eigen::Vector2d seen = truth_camera.project(w.T_cam_target_seen() * point);
    const Eigen::Vector2d truth = truth_camera.project(w.T_cam_target() * point);
    sum += (seen - truth).cwiseAbs2();
    ++n;
  }
  const Eigen::Vector2d rms = (sum / n).cwiseSqrt();
  EXPECT_NEAR(rms.x(), 2.0, 0.2);
  EXPECT_NEAR(rms.y(), 2.0, 0.2);
  // And smears: a sway that swings the image and brings it back within the exposure is drawn
  // over the subframes its swing calls for, not over its (equal) first and last poses alone.
  auto sharpness = [&](double vibration_px) {
    CameraSimParams p = sharp();
    p.vibration_px = vibration_px;
    CameraSim cam(camera, layout, p, 1);
    std::vector<Eigen::Isometry3d> poses;
    for (int i = 0; i <= 12; ++i) {
      // One period over the exposure, 6 px either way at 0.8 m.
      const double ox = 6 * 0.8 / camera.fx * std::sin(2 * M_PI * i / 12);
      poses.push_back(camera_above_target(0.8, ox, 0));
    }
    cv::Mat lap;
    cv::Laplacian(cam.capture(poses, 0), lap, CV_64F);
    cv::Scalar mean, sd;
    cv::meanStdDev(lap, mean, sd);
    return sd[0];
  };
  EXPECT_LT(sharpness(2.0), 0.8 * sharpness(0));
  Scenario still = quiet();
  World calm(still, camera, layout, mount);
  calm.step({0, 0, 0, 0}, 0.001);
  EXPECT_TRUE(calm.T_cam_target_seen().isApprox(calm.T_cam_target(), 0));
}

// As the battery sags the motors lose thrust: 10 % on an empty battery with the scenario's
// figure, none on a full one; hover thrust on an empty battery no longer holds the drone up.
TEST_F(WorldFixture, AnEmptyBatteryLosesTheScenariosShareOfTheThrust) {
  Scenario s = quiet();
  s.thrust_loss_empty = 0.1;
  s.camera.rate_hz = 1;
  const double hover = s.airframe.mass_kg * s.airframe.gravity / 4;
  // At 1.05 times hover thrust: up on a full battery, down on an empty one.
  const double f = 1.05 * hover;
  World full(s, camera, layout, mount), empty(s, camera, layout, mount);
  empty.set_battery_charge(0);
  for (int i = 0; i < 1500; ++i) {
    full.step({f, f, f, f}, 0.001);
    empty.step({f, f, f, f}, 0.001);
  }
  EXPECT_FALSE(full.drone().resting());
  EXPECT_LT(full.drone().state().p.z(), -0.05);
  EXPECT_TRUE(empty.drone().resting()) << "0.95 of hover thrust lifted it";
}

}  // namespace
}  // namespace alight::sim
