#pragma once

#include <string>
#include <vector>

#include "common/camera_config.hpp"
#include "common/config.hpp"
#include "protocol/vrpn/mocap_feed.hpp"
#include "sim/camera_sim.hpp"
#include "sim/ground_vehicle.hpp"
#include "sim/lab_errors.hpp"
#include "sim/quadrotor.hpp"
#include "sim/wind.hpp"

// A simulated experiment as configuration (config/scenarios/*.yaml): the vehicle's route, the
// drone's start, what the camera and the mocap suffer, the link's latency, and which of the
// paper's two experiments the mission flies.
namespace alight::sim {

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 90;       // the run ends (not landed) after this much simulated time
  uint32_t seed = 1;
  bool moving_platform = false;
  double start_after_s = 1.0;   // the start command is given this long after the run begins
  std::string kf = "kf_paper_static.yaml";  // the ground station's filter preset for this run
  // Lockstep: an answer is applied this long after its frame's capture (the median).
  double link_latency_s = 0.02;
  double link_latency_p99_s = 0;  // and its 99th percentile (log-normal); 0: always the median
  double answer_loss = 0;         // lockstep: the share of answers lost on the way
  bool paced_delays = false;  // paced runs too: the link's delay and loss and the mocap's latency
  Eigen::Vector3d drone_start = Eigen::Vector3d::Zero();  // x, y on the floor (m) and yaw (rad)
  double start_jitter_m = 0.1;  // each seed moves the drone's start by up to this in x and y
  double speed_jitter = 0.1;    // and scales the vehicle's speeds by up to this fraction
  common::CameraConfig camera_files;  // the nominal camera: calibration, layout, mounting
  CameraErrors camera_errors;         // the true camera against it
  double stamp_offset_s = 0;          // an image's capture stamp minus its true mid-exposure
  double stamp_jitter_s = 0;          // the stamp's scatter about that (1 sigma)
  VehicleParams vehicle;
  CameraSimParams camera;
  protocol::vrpn::FeedParams mocap;
  double mocap_latency_s = 0.005;  // lockstep: a mocap sample reaches the drone this much later
  // Lockstep: that latency's scatter (1 sigma), the samples kept in order.
  double mocap_latency_jitter_s = 0;
  // The rigid bodies' origins against the drone's airframe and the plate's centre.
  PivotOffset drone_pivot, platform_pivot;
  // Sensor failures, for the failsafe tests: once the drone has been above the height and comes
  // down through it, its mocap samples stop for good (mocap_sim.drone_lost_below_m), or the sonar
  // answers no more echoes (airframe.sonar_dead_below_m). 0: never.
  double drone_mocap_lost_below_m = 0;
  double sonar_dead_below_m = 0;
  QuadrotorParams airframe;
  WindParams wind;
  bool ground_effect = false;  // the rotors' thrust grows near a surface below
  double thrust_loss_empty = 0;  // the share of its thrust a motor has lost on an empty battery
  double rotor_radius_m = 0.1;
  ImuParams imu;
  double sonar_noise_m = 0.005;
};

// The scenario sections of `cfg` (scenario, vehicle, camera, camera_sim, mocap_sim, airframe),
// checked.
Scenario load_scenario(common::Config& cfg);
// The scenario as flown with its seed: the drone's start and the vehicle's speeds varied
// within the jitters, so that a campaign's seeds fly different flights, not only different
// noise. Pure: the same scenario and seed give the same result.
Scenario with_seed_variation(const Scenario& s);
// The section names, so a caller can route --set overrides to the scenario file.
const std::vector<std::string>& scenario_sections();
// Every scenario key with its default, unit and range.
std::string describe_scenario_params();

}  // namespace alight::sim
