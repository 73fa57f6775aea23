#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <optional>
#include <random>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "protocol/vrpn/mocap_feed.hpp"
#include "sim/camera_sim.hpp"
#include "sim/ground_vehicle.hpp"
#include "sim/quadrotor.hpp"
#include "sim/scenario.hpp"

// The whole simulated world of one run, stepped at a fixed rate: the drone, the vehicle and
// its plate, and the sensors that look at them (IMU, sonar, camera, the mocap system). Pure
// and deterministic for the scenario's seed; who paces it and who listens is the caller's.
namespace alight::sim {

struct WorldStep {
  ContactEvent contact;
  std::optional<protocol::vrpn::FeedSample> drone_mocap;  // a mocap sample is due this step
  std::optional<protocol::vrpn::FeedSample> ugv_mocap;
};

struct CameraShot {
  cv::Mat image;
  double capture_time_s = 0;  // the stamp the drone gives it: the middle of the exposure, with the
                              // scenario's stamp error
  double mid_exposure_s = 0;  // the true middle of the exposure
  uint32_t seq = 0;
};

class World {
 public:
  // The camera and its mount as the configuration gives them; the world's own are those with
  // the scenario's camera errors.
  World(const Scenario& s, const common::CameraModel& camera, const common::MarkerLayout& layout,
        const common::CameraExtrinsics& mount);

  // Advances by dt (seconds, fixed: the caller's physics step) with the given motor commands.
  WorldStep step(const std::array<double, 4>& motor_n, double dt);

  double time() const { return t_; }
  const Quadrotor& drone() const { return drone_; }
  const GroundVehicle& vehicle() const { return vehicle_; }
  // The battery's charge (0 empty, 1 full), which the scenario's thrust loss follows; the
  // caller's battery model sets it.
  void set_battery_charge(double fraction) { battery_charge_ = fraction; }
  // IMU sample, dt after the previous one.
  void imu(double dt, Eigen::Vector3d& gyro, Eigen::Vector3d& accel);
  // Sonar: height of the drone above whatever is under it, with noise; nothing once the
  // scenario's sonar failure has struck.
  std::optional<double> sonar();
  // Whether the scenario's failures have struck.
  bool drone_mocap_lost() const { return mocap_lost_.struck; }
  bool sonar_dead() const { return sonar_dead_.struck; }
  // Whether a camera frame ends its exposure now, and that frame.
  bool camera_due() const { return t_ + 1e-9 >= next_frame_s_; }
  CameraShot capture();
  Eigen::Isometry3d T_cam_target() const;  // now, the truth
  // The rig as it truly is, for judging a calibration of it: the camera in the drone's mocap
  // body (its mount and the body's pivot together), and the marker in the platform's mocap
  // body, now.
  Eigen::Isometry3d T_mocap_body_cam() const { return drone_pivot_.inverse() * T_body_cam_; }
  Eigen::Isometry3d T_platform_body_target() const;
  const common::CameraModel& camera_model() const { return camera_.camera(); }  // as it truly is
  // Where the camera looks from now: the truth, shaken by the scenario's vibration.
  Eigen::Isometry3d T_cam_target_seen() const;
  // The surface under the drone now.
  Surface surface_below() const;

 private:
  // A failure at a height: armed once above it, struck for good on coming down through it
  // (not on a climb past the plate's edge, where the height over what is below drops too).
  struct FailureBelow {
    double height_m = 0;
    bool armed = false, struck = false;
    void update(double h, double vz_down) {
      if (height_m <= 0 || struck) return;
      armed = armed || h > height_m;
      struck = armed && h < height_m && vz_down > 0.05;
    }
  };
  struct Past {
    double t;
    Eigen::Isometry3d T_cam_target;
  };
  Scenario sc_;
  common::CameraExtrinsics mount_;
  Eigen::Isometry3d T_world_plate()
      const;  // the plate's body frame (z down), unturned to the target's
  Eigen::Isometry3d T_body_cam_;
  Quadrotor drone_;
  GroundVehicle vehicle_;
  ImuModel imu_;
  CameraSim camera_;
  protocol::vrpn::MocapFeed drone_feed_, ugv_feed_;
  std::mt19937 rng_, stamp_rng_;
  // One each: a draw caches the next value.
  std::normal_distribution<double> unit_{0.0, 1.0}, stamp_unit_{0.0, 1.0};
  Eigen::Isometry3d drone_pivot_, platform_pivot_;
  double vibration_phase_[2] = {0, 0};
  double t_ = 0;
  double next_frame_s_;
  uint32_t frame_seq_ = 0;
  Wind wind_;
  double battery_charge_ = 1;
  std::deque<Past> past_;  // the last exposure's (and readout's) worth of camera poses
  FailureBelow mocap_lost_, sonar_dead_;
};

}  // namespace alight::sim
