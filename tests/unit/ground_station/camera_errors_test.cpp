// What a camera that is not quite its files does to the station's measurement: the simulator
// draws through the scenario's true calibration and mount, the station measures through the
// nominal ones, as in a lab whose camera was calibrated or mounted slightly off.
#include <gtest/gtest.h>

#include <cmath>

#include "common/camera_config.hpp"
#include "ground_station/vision/marker_detector.hpp"
#include "ground_station/vision/marker_pose.hpp"
#include "ground_station/vision/target_measurement.hpp"
#include "sim/camera_sim.hpp"
#include "sim/ground_vehicle.hpp"
#include "sim/lab_errors.hpp"

namespace alight::ground_station::vision {
namespace {

constexpr double kDeg = M_PI / 180;

struct Measured {
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  // measured minus true target position, world
  bool found = false;
};

class CameraErrorsFixture : public ::testing::Test {
 protected:
  common::CameraModel camera =
      common::load_camera_model(common::config_path("camera_ardrone2_bottom.yaml"));
  common::MarkerLayout layout =
      common::load_marker_layout(common::config_path("marker_earuco.yaml"));
  common::CameraExtrinsics mount = common::extrinsics(common::CameraConfig{});

  // The drone level at height h (body above the plate), heading yaw, over the plate's centre;
  // its pose known exactly, as mocap gives it.
  Measured measure(const sim::CameraErrors& e, double h, double yaw) const {
    sim::VehicleParams v;
    v.start = {0.4, -0.3, 0.2};
    const sim::GroundVehicle plate(v);
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_world_body.translation() = Eigen::Vector3d(0.4, -0.3, -v.plate_height_m - h);
    const auto truth = sim::true_mount(mount, e);
    Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
    T_body_cam.linear() = truth.q_body_cam.toRotationMatrix();
    T_body_cam.translation() = truth.t_body_cam;
    const Eigen::Isometry3d T_cam_target =
        (T_world_body * T_body_cam).inverse() * plate.T_world_target();
    sim::CameraSimParams p;
    p.noise_sigma = 2;
    sim::CameraSim cam(sim::true_camera(camera, e), layout, p, 3);
    const cv::Mat image = cam.capture({T_cam_target}, 0);

    Measured out;
    const MarkerDetector detector(layout);
    const PoseEstimator poses(camera, layout);
    const auto found = detector.detect(image);
    PoseHints hints;
    hints.up_cam = level_up_in_camera(Eigen::Quaterniond(T_world_body.linear()), mount);
    const auto pose = found.markers.size() > 1 ? poses.solve_joint(found.markers, hints)
                      : found.markers.empty()  ? std::nullopt
                                               : poses.solve(found.markers.front(), hints);
    if (!pose) return out;
    out.found = true;
    out.error = target_in_world(T_world_body, mount, pose->T_cam_target).p_world -
                plate.T_world_target().translation();
    return out;
  }
};

// A camera tipped 1.5 degrees towards the nose, believed straight down: the target is
// measured h tan(1.5 deg) behind where it is, along the drone's heading, whatever the heading.
TEST_F(CameraErrorsFixture, AMountTilted1_5DegreesBiasesTheMeasurementByHTimesTan1_5) {
  sim::CameraErrors tilted;
  tilted.mount_rotation_rad = {0, 1.5 * kDeg, 0};
  for (double h : {0.7, 1.1, 1.5}) {
    for (double yaw : {0.0, 0.8, 2.5}) {
      const auto ideal = measure({}, h, yaw), off = measure(tilted, h, yaw);
      ASSERT_TRUE(ideal.found && off.found) << h << " m, yaw " << yaw;
      // The camera is 2 cm below the body: h - 0.02 above the plate.
      const double bias = (h - 0.02) * std::tan(1.5 * kDeg);
      const Eigen::Vector3d expected = -bias * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
      EXPECT_LT(ideal.error.head<2>().norm(), 0.003)
          << h << " m, yaw " << yaw << ": the ideal camera is not ideal";
      EXPECT_LT((off.error - expected).head<2>().norm(), 0.003)
          << h << " m, yaw " << yaw << ": measured error " << off.error.transpose() << ", expected "
          << expected.transpose();
    }
  }
}

// A focal length 3 % longer than the file's draws the marker 3 % larger: the station, through
// the file, puts it nearer by about that share of the height.
TEST_F(CameraErrorsFixture, AFocalLength3PercentLongMeasuresTheTargetNearer) {
  sim::CameraErrors longer;
  longer.focal_scale = 0.03;
  for (double h : {0.8, 1.4}) {
    const auto off = measure(longer, h, 0.3);
    ASSERT_TRUE(off.found) << h;
    const double cam_h = h - 0.02;
    // World z is down: nearer the camera is up, a negative error.
    EXPECT_NEAR(off.error.z(), -cam_h * (1 - 1 / 1.03), 0.004) << h << " m";
  }
}

}  // namespace
}  // namespace alight::ground_station::vision
