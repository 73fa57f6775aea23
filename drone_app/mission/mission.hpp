#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "drone_app/mission/calibration_pattern.hpp"

// The landing mission as data: states, a table of transitions with their
// triggers and reasons, and a pure next(). Which setpoints each state flies is the runner's
// business; what may spin the motors is the safety gate's.
namespace alight::drone_app::mission {

enum class State : uint8_t {
  kIdle,          // on the ground, motors off
  kArmed,         // motors at idle, waiting for the start
  kTakingOff,     // climbing to the hover altitude over the take-off point
  kHover,         // holding the hover altitude on mocap
  kTrackOnMocap,  // moving platform: following its mocap pose while the filter converges
  kAlign,         // over the predicted target at hover altitude, until aligned long enough
  kDescend,       // z_d falls at the configured rate, x and y on the prediction
  kTouchdown,     // a small constant height over the platform, then motors stop; or, landing
                  // on contact, on down until the plate holds the drone
  kLanded,        // motors stopped on the platform
  kTargetLost,    // failsafe: holding on the last prediction
  kSearch,        // failsafe: climbing to widen the view
  kLinkLost,      // failsafe: no ground station; holding position on mocap
  kMocapLost,     // failsafe: no position feedback; descending slowly, level, on the sonar
  kBatteryLow,    // failsafe: landing in place now
  kAbort,         // operator: hold, then land in place
  kLandInPlace,   // descending at the current x, y on mocap
  kKill,          // operator: motors off at once
  kCalibrate,  // the calibration flight (mission.calibration_flight): the pattern over the static
               // marker
};
inline constexpr int kStateCount = 18;
std::string_view name(State s);

// What the mission sees each control cycle. Times are seconds; heights metres, up positive.
struct Inputs {
  double time_in_state_s = 0;
  bool start = false, land = false, abort = false, kill = false;  // operator commands
  bool motor_fault = false;      // the motors refused to arm or were stopped by their watchdog
  bool ready_to_arm = false;     // IMU calibrated, mocap fresh, link up
  bool mocap_fresh = true;
  bool link_up = true;
  double link_down_s = 0;
  bool battery_low = false;
  bool target_fresh = false;     // a detection in the last target_timeout_s
  double target_lost_s = 0;      // time since the last detection
  bool filter_converged = false; // the estimator's position sigma is under its threshold
  bool moving_platform = false;  // the configured experiment
  double altitude_m = 0;         // above the take-off ground
  double height_over_target_m = 0;
  double horizontal_error_m = 1e9;  // to the predicted target
  double aligned_for_s = 0;         // time the error has stayed under align_error_m
  bool on_ground = true;            // contact: a fresh sonar echo at its minimum, or at rest at low thrust
  bool contact = false;  // in Touchdown, landing on contact: the plate holds the drone up
  int search_tries = 0;             // climbs done since the target was lost
  bool numeric_fault = false;       // the last command was not finite and was replaced
  bool landing_overdue = false;     // a landing in place has lasted far longer than its height needs
};

struct Params {
  double hover_altitude_m = 1.5;
  double altitude_tolerance_m = 0.1;
  double align_error_m = 0.10;
  double align_hold_s = 1.0;
  double touchdown_height_m = 0.15;
  double touchdown_hold_s = 0.5;
  double target_lost_hold_s = 1.0;
  double search_climb_s = 3.0;
  int search_max_tries = 2;
  double link_lost_land_after_s = 5.0;
  double abort_hold_s = 2.0;
  double track_min_s = 3.0;  // moving platform: follow on mocap at least this long
  // Before the landing, the calibration pattern over a static marker, once it is in view.
  bool calibration_flight = false;
  CalibrationPattern calibration;
  // Touchdown goes on down onto the plate and stops the motors on contact, instead of at
  // touchdown_height_m over it: the drop is gone. Without a contact felt in contact_timeout_s
  // the motors stop all the same.
  bool land_on_contact = false;
  double contact_timeout_s = 3.0;
};

struct Transition {
  State to;
  std::string_view reason;
};

// The transition this cycle, if any. Rows are tried in order: kill, then the failsafes, then
// the flight itself, so a more urgent trigger always wins.
std::optional<Transition> next(State s, const Inputs& in, const Params& p);

// Whether the motors may spin in a state: the safety gate, separate from the mission.
bool motors_allowed(State s);

}  // namespace alight::drone_app::mission
