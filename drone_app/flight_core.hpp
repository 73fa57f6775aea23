#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "drone_app/control/control_params.hpp"
#include "drone_app/control/land_detector.hpp"
#include "drone_app/control/vertical_speed.hpp"
#include "drone_app/hal/hal.hpp"
#include "drone_app/mission/mission.hpp"
#include "protocol/messages.hpp"

namespace alight::drone_app {

// Setpoints of the landing, beyond the mission's thresholds.
struct FlightParams {
  double climb_rate_mps = 0.5;       // take-off and search climbs
  double descent_rate_mps = 0.2;     // ours (the paper gives none): slow, to keep the images sharp
  double land_in_place_rate_mps = 0.3;
  double search_climb_m = 1.0;       // each search climbs this much above where it started
  double mocap_timeout_s = 0.2;      // older poses are stale
  double target_timeout_s = 0.3;     // a detection older than this is no longer fresh
  double filter_sigma_ok_m = 0.15;   // the filter is converged under this position sigma
  double filter_agree_m = 0.08;      // and, with the platform on mocap, its prediction this close
  double trust_sigma_m = 0.5;        // a prediction less certain than this is not flown to
  double descent_pause_error_m = 0.15;  // the descent waits while the error is larger
  // When set (> 0): the marker's centre this far off the camera's axis, seen from the drone on
  // the prediction, makes the descent wait; from half of it, it slows in proportion. Near the
  // plate a few centimetres off is already at the image's edge, which a fixed horizontal error
  // does not see. 20 suits the AR.Drone 2's bottom camera (20 degrees either side of its axis
  // across its short side). Off by default: a drone held off its aim by a steady error waits
  // there, which cost lab_moving landings within its minute (see the README).
  double descent_pause_view_deg = 0;
  // Integral action on the horizontal position error, (m/s^2) per (m s): a steady push (a
  // mocap body defined a degree off the airframe's, a draught) otherwise holds the drone
  // a / kx off its aim. On by default, at 2 (0 is the paper's law), measured on every
  // scenario in docs/design.md. Its share is limited to position_integral_max_mps2. It grows only
  // while the drone holds an aim (hover, tracking, aligning, descending) within
  // position_integral_zone_m of it and the command is not saturated: chasing a platform, climbing
  // in a search or coming back from a mocap dropout, the error is the chase's, not a push's, and an
  // integral grown on it overshoots. Over a target it aims at the target as it is now, not at the
  // prediction's lead (target_lead_s).
  double position_ki = 2;
  double position_integral_max_mps2 = 1.0;
  double position_integral_zone_m = 0.2;
  bool follow_target_heading = false;
  bool compensate_latency = true;    // move the prediction on by its age, with its velocity
  double ground_height_m = 0.05;     // sonar below this: on the ground
  double sonar_timeout_s = 0.2;      // an older echo is no echo: the sonar has stopped
  double mocap_lost_descent_mps = 0.4;  // vertical speed of the descent without mocap
};

struct TargetMocap {
  int64_t time_ns = 0;                             // when it arrived, on the drone's clock
  Eigen::Vector4d pose = Eigen::Vector4d::Zero();  // x y z psi, world
  Eigen::Vector2d v = Eigen::Vector2d::Zero();     // vx vy, world
};
// Where the marker sits in the platform's mocap body, whose origin and axes are wherever the
// body was defined in the mocap software: its centre in the body's x-y plane and its x axis
// turned about the body's z (ground_station calibrate-rig measures both).
struct TargetMarkerOffset {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double yaw_rad = 0;
};
// A mocap pose of the platform as FlightCore takes it: the marker's position and heading, and
// the body's horizontal velocity.
TargetMocap to_target_mocap(const hal::PoseSample& p, const TargetMarkerOffset& marker = {});

// One control cycle's inputs, gathered by the runner from the HAL and the link.
struct FlightInputs {
  int64_t now_ns = 0;
  std::optional<hal::ImuSample> imu;
  std::optional<hal::PoseSample> pose;
  std::optional<hal::AltitudeSample> altitude;
  std::optional<hal::BatterySample> battery;
  bool battery_low = false;
  bool link_up = true;
  double link_down_s = 0;
  std::optional<protocol::TargetState> target;  // the latest answer
  // The platform's own mocap pose, when the drone's mocap client tracks it (fresh within
  // mocap_timeout_s): the reference of TrackOnMocap while the filter converges, and the check
  // that the filter has converged to the truth and not only to itself.
  std::optional<TargetMocap> target_mocap;
  int64_t target_received_ns = 0;               // when it arrived (drone's clock)
  bool start = false, land = false, abort = false, kill = false;
  bool motor_fault = false;  // hal::Motors::fault(): refused to arm, or stopped by the platform's safety
  bool moving_platform = false;
};

struct FlightOutputs {
  std::array<double, 4> motor_n{};
  bool motors_on = false;
  mission::State state = mission::State::kIdle;
  std::optional<mission::Transition> transition;  // taken this cycle, with its reason
  Eigen::Vector3d p_d = Eigen::Vector3d::Zero();  // the position setpoint flown
  double psi_d = 0;
  // Non-empty when an input was not usable this cycle (non-finite, or beyond what the drone
  // can do) and was ignored, or the command came out non-finite and was replaced by the level
  // descent: why, for the runner's log.
  std::string_view fault;
  // Empty when a start would arm this cycle; else what stops it, for the operator.
  std::string_view not_ready;
};

// The flight application's pure step: estimator, mission, setpoints, laws and
// mixer, with no threads, clocks or I/O. The runner calls step() once a loop period.
//
// Nothing a sensor, the mocap or the link hands it can make it command something that is not
// a finite thrust: a sample with a non-finite or impossible value is ignored (a pose is then
// the last good one, which ages out into the mocap-loss failsafe), and a command that comes
// out non-finite all the same is replaced by the level descent of MocapLost, to which the
// mission then goes. Zero thrust in the air is never the answer to a bad number.
class FlightCore {
 public:
  FlightCore(const control::ControlConfig& control, const mission::Params& mission, const FlightParams& flight);

  FlightOutputs step(const FlightInputs& in, double dt);

  mission::State state() const { return state_; }
  const control::AttitudeEstimator& estimator() const { return estimator_; }

 private:
  mission::Inputs mission_inputs(const FlightInputs& in, bool pose_fresh, bool sonar_fresh, double dt);
  // The inputs with every unusable sample removed (the pose: the last good one), why in fault:
  // in itself when all is well, else a corrected copy in scratch_.
  const FlightInputs& usable(const FlightInputs& in, std::string_view& fault);
  void track_vertical_speed(const FlightInputs& in, bool pose_fresh, bool sonar_fresh, double dt);
  // Touchdown's two steps to a contact, landing on contact (press_, still_s_).
  void track_contact(const FlightInputs& in, bool pose_fresh, double dt);
  // MocapLost's command: level, descending at mocap_lost_descent_mps on the vertical speed.
  control::ThrustCommand mocap_lost_descent(const Eigen::Quaterniond& q, double dt);
  // A landing in place or after mocap loss that has taken far longer than its height needs.
  double landing_budget_s() const;
  std::optional<Eigen::Vector4d> target_now(const FlightInputs& in) const;  // x y z psi, latency-compensated
  Eigen::Vector2d target_velocity(const FlightInputs& in) const;
  // Seconds the flown prediction is ahead of the target now (see target_now).
  double target_lead_s(const FlightInputs& in) const;  // predicted vx vy, or zero
  const TargetMocap* platform_mocap(const FlightInputs& in) const;          // when fresh, else null

  control::ControlConfig c_;
  mission::Params mp_;
  FlightParams fp_;
  control::AttitudeEstimator estimator_;
  control::Mixer mixer_;
  bool estimator_ready_ = false;
  mission::State state_ = mission::State::kIdle;
  double time_in_state_s_ = 0;
  double aligned_for_s_ = 0;
  int search_tries_ = 0;
  Eigen::Vector3d hold_ = Eigen::Vector3d::Zero();      // where the current state holds or starts
  Eigen::Vector3d setpoint_ = Eigen::Vector3d::Zero();  // the moving setpoint (climbs, descents)
  double hold_psi_ = 0;
  Eigen::Vector3d calibration_centre_ =
      Eigen::Vector3d::Zero();  // the marker, when the pattern began
  std::optional<Eigen::Vector4d> last_target_;
  int64_t last_detection_ns_ = 0;  // capture time of the newest answer with a detection
  bool detected_once_ = false;
  double horizontal_error_m_ = 1e9;
  Eigen::Vector2d position_integral_ = Eigen::Vector2d::Zero();  // m/s^2, world x y
  double view_angle_rad_ = M_PI / 2;          // the marker's centre off the camera's axis (body z)
  std::optional<hal::PoseSample> last_pose_;  // the newest usable pose
  FlightInputs scratch_;
  control::VerticalSpeedEstimator vz_;
  control::LandDetector land_;
  control::LandDetector contact_;  // Touchdown's, landing on contact
  // Once it may be in contact: the thrust it presses down with (of hover; < 0 before), and how
  // long since the mocap height last moved from still_z_.
  double press_ = -1;
  double still_z_ = 0, still_s_ = 0;
  double thrust_fraction_ = 0;  // last cycle's thrust over the hover thrust
  bool numeric_fault_ = false;  // last cycle's command was not finite
  double descent_integral_ = 0;  // MocapLost's descent: m/s^2
  double landing_budget_s_ = 0;
};

}  // namespace alight::drone_app
