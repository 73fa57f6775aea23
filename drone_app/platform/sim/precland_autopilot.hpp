#pragma once

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string_view>

#include "drone_app/control/control_params.hpp"
#include "drone_app/control/quadrotor_control.hpp"
#include "drone_app/mission/mission.hpp"

// The simulator's stand-in for a PX4 vehicle landing on alight's LANDING_TARGETs: its
// precision land mode as src/modules/navigator/precland.cpp flies it, on its position
// controller's cascade (a position error times MPC_XY_P is a velocity setpoint), with the
// defaults of precland_params.c and of that controller. What it leaves out: the search climb
// (PLD_SRCH_ALT is 10 m, above a lab's ceiling: a target not seen within search_timeout_s is a
// landing in place, PX4's fallback), the setpoint's slew-rate limit (the speed limit stands for
// it) and the landing's slow-down near the ground. It is not PX4: it is what the station's
// messages make a vehicle that flies that way do, in the simulator.
namespace alight::drone_app::sim_platform {

struct PreclandParams {
  double takeoff_alt_m = 1.5;  // above the floor: the lab's mission climbs here first
  double hacc_rad_m = 0.2;     // PLD_HACC_RAD: descend once this close above the target (each axis)
  double above_target_s = 2.0;   // precland.cpp: that close for this long
  double btout_s = 5.0;          // PLD_BTOUT: a target older than this is lost
  double fappr_alt_m = 0.1;      // PLD_FAPPR_ALT: below this over the target, land without it
  double final_timeout_s = 0.5;  // precland.cpp: near the ground a target this old is lost
  double search_timeout_s = 10;  // PLD_SRCH_TOUT: no target for this long at the start point
  double xy_p = 0.95;            // MPC_XY_P, 1/s
  double z_p = 1.0;              // MPC_Z_P, 1/s
  double xy_speed_max_mps = 1.0;
  double climb_mps = 1.0;
  double land_speed_mps = 0.7;    // MPC_LAND_SPEED
  double landed_speed_mps = 0.1;  // descending slower than this while told to land ...
  double landed_after_s = 0.5;    // ... for this long: landed (the land detector), motors off
};

enum class PreclandState {
  kIdle,
  kTakeoff,
  kStart,
  kHorizontalApproach,
  kDescendAboveTarget,
  kFinalApproach,
  kFallback,
  kLanded
};
std::string_view name(PreclandState s);
// The mission state the simulator's report shows it as.
mission::State report_state(PreclandState s);

struct PreclandInputs {
  double t_s = 0;
  // The vehicle's own estimate (the simulator gives it the mocap pose it gets, as external
  // vision feeds PX4's estimator) and its gyro.
  std::optional<Eigen::Vector3d> p, v;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  // A LANDING_TARGET that arrived this cycle: the target's position in the local frame.
  std::optional<Eigen::Vector3d> target;
  bool start = false;  // the land command
  // The mission's land waypoint: where precision landing starts (PX4 flies there at its
  // approach altitude and looks for the target on the way) and goes back to when it loses the
  // target. A lab's script moves it onto a moving platform, on the platform's mocap, as a
  // companion does with a reposition command; none keeps the last, or, at the land command,
  // is where it took off.
  std::optional<Eigen::Vector2d> land_xy;
};

struct PreclandOutputs {
  std::array<double, 4> motor_n{};
  bool motors_on = false;
  PreclandState state = PreclandState::kIdle;
  std::optional<std::string_view> transition;      // why, when the state changed this cycle
  Eigen::Vector3d p_sp = Eigen::Vector3d::Zero();  // where it flies to (z: its altitude's)
};

class PreclandAutopilot {
 public:
  PreclandAutopilot(const control::ControlConfig& control, const PreclandParams& params);
  PreclandOutputs step(const PreclandInputs& in);
  PreclandState state() const { return state_; }

 private:
  void go(PreclandState s, std::string_view why, double t_s, PreclandOutputs& out);
  bool target_valid(double t_s) const { return have_target_ && t_s - target_time_s_ <= p_.btout_s; }

  control::ControlConfig control_;
  PreclandParams p_;
  control::Mixer mixer_;
  PreclandState state_ = PreclandState::kIdle;
  double state_since_s_ = 0;
  bool have_target_ = false;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  double target_time_s_ = 0;
  Eigen::Vector3d sp_ = Eigen::Vector3d::Zero();  // position setpoint
  Eigen::Vector2d land_xy_ = Eigen::Vector2d::Zero();
  double approach_z_ = 0;
  double psi_ = 0;             // the heading it took off with, held
  double above_since_s_ = -1;  // within hacc_rad since, or -1
  double slow_since_s_ = -1;   // not descending since, or -1
};

}  // namespace alight::drone_app::sim_platform
