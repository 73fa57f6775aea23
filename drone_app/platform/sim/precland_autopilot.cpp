#include "drone_app/platform/sim/precland_autopilot.hpp"

#include <algorithm>

#include "common/quaternion.hpp"

namespace alight::drone_app::sim_platform {

std::string_view name(PreclandState s) {
  switch (s) {
    case PreclandState::kIdle:
      return "Idle";
    case PreclandState::kTakeoff:
      return "Takeoff";
    case PreclandState::kStart:
      return "Start";
    case PreclandState::kHorizontalApproach:
      return "HorizontalApproach";
    case PreclandState::kDescendAboveTarget:
      return "DescendAboveTarget";
    case PreclandState::kFinalApproach:
      return "FinalApproach";
    case PreclandState::kFallback:
      return "Fallback";
    case PreclandState::kLanded:
      return "Landed";
  }
  return "?";
}

mission::State report_state(PreclandState s) {
  switch (s) {
    case PreclandState::kIdle:
      return mission::State::kIdle;
    case PreclandState::kTakeoff:
      return mission::State::kTakingOff;
    case PreclandState::kStart:
      return mission::State::kHover;
    case PreclandState::kHorizontalApproach:
      return mission::State::kAlign;
    case PreclandState::kDescendAboveTarget:
      return mission::State::kDescend;
    case PreclandState::kFinalApproach:
      return mission::State::kTouchdown;
    case PreclandState::kFallback:
      return mission::State::kLandInPlace;
    case PreclandState::kLanded:
      return mission::State::kLanded;
  }
  return mission::State::kIdle;
}

PreclandAutopilot::PreclandAutopilot(const control::ControlConfig& control,
                                     const PreclandParams& params)
    : control_(control), p_(params), mixer_(control.mixer) {}

void PreclandAutopilot::go(PreclandState s, std::string_view why, double t_s,
                           PreclandOutputs& out) {
  state_ = s;
  state_since_s_ = t_s;
  above_since_s_ = -1;
  slow_since_s_ = -1;
  out.transition = why;
}

PreclandOutputs PreclandAutopilot::step(const PreclandInputs& in) {
  PreclandOutputs out;
  const double t = in.t_s;
  const bool fresh = in.target.has_value();
  if (fresh) {
    have_target_ = true;
    target_ = *in.target;
    target_time_s_ = t;
  }
  if (!in.p || !in.v) {
    // No estimate (its mocap has not come yet): nothing can be flown; on the ground, nothing is.
    out.state = state_;
    out.motors_on = false;
    return out;
  }
  const Eigen::Vector3d& p = *in.p;
  const Eigen::Vector3d& v = *in.v;
  if (in.land_xy && state_ != PreclandState::kIdle) land_xy_ = *in.land_xy;
  switch (state_) {
    case PreclandState::kIdle:
      if (!in.start) {
        out.state = state_;
        return out;
      }
      sp_ = Eigen::Vector3d(p.x(), p.y(), -p_.takeoff_alt_m);
      land_xy_ = in.land_xy.value_or(p.head<2>());
      psi_ = common::yaw_of(in.q);
      go(PreclandState::kTakeoff, "land command: climbing to the start altitude", t, out);
      break;
    case PreclandState::kTakeoff:
      if (std::abs(p.z() - sp_.z()) < 0.1) {
        sp_.head<2>() = land_xy_;
        go(PreclandState::kStart, "at the start altitude: flying to the land waypoint", t, out);
      }
      break;
    case PreclandState::kStart:
      sp_.head<2>() = land_xy_;
      if (fresh && target_valid(t)) {
        approach_z_ = p.z();
        go(PreclandState::kHorizontalApproach, "target seen: flying above it", t, out);
      } else if (t - state_since_s_ > p_.search_timeout_s) {
        sp_ = p;
        go(PreclandState::kFallback, "no target: landing where it is", t, out);
      }
      break;
    case PreclandState::kHorizontalApproach: {
      if (!target_valid(t)) {
        sp_.z() = p.z();
        go(PreclandState::kStart, "target lost in the approach: back to the land waypoint", t, out);
        break;
      }
      sp_ = Eigen::Vector3d(target_.x(), target_.y(), approach_z_);
      const bool above = std::abs(target_.x() - p.x()) < p_.hacc_rad_m &&
                         std::abs(target_.y() - p.y()) < p_.hacc_rad_m;
      if (!above) {
        above_since_s_ = -1;
      } else if (above_since_s_ < 0) {
        above_since_s_ = t;
      } else if (t - above_since_s_ > p_.above_target_s) {
        go(PreclandState::kDescendAboveTarget, "above the target: descending on it", t, out);
      }
      break;
    }
    case PreclandState::kDescendAboveTarget: {
      const bool near_ground = target_valid(t) && target_.z() - p.z() < p_.fappr_alt_m;
      const bool usable = near_ground ? t - target_time_s_ < p_.final_timeout_s : target_valid(t);
      if (usable) {
        sp_.head<2>() = target_.head<2>();
      } else if (near_ground) {
        go(PreclandState::kFinalApproach, "target lost near the ground: final approach", t, out);
      } else {
        sp_.z() = p.z();
        go(PreclandState::kStart, "target lost in the descent: back to the land waypoint", t, out);
      }
      break;
    }
    case PreclandState::kFinalApproach:
    case PreclandState::kFallback:
    case PreclandState::kLanded:
      break;
  }
  out.state = state_;
  out.p_sp = sp_;
  if (state_ == PreclandState::kLanded || state_ == PreclandState::kIdle) return out;
  const bool landing = state_ == PreclandState::kDescendAboveTarget ||
                       state_ == PreclandState::kFinalApproach ||
                       state_ == PreclandState::kFallback;
  // The land detector: told to descend, and not descending.
  if (landing && v.z() < p_.landed_speed_mps && t - state_since_s_ > p_.landed_after_s) {
    if (slow_since_s_ < 0) slow_since_s_ = t;
    if (t - slow_since_s_ >= p_.landed_after_s) {
      go(PreclandState::kLanded, "landed: no descent while landing", t, out);
      out.state = state_;
      return out;
    }
  } else {
    slow_since_s_ = -1;
  }
  // The position loop: a velocity setpoint, flown by the velocity loop below.
  Eigen::Vector3d v_sp;
  Eigen::Vector2d v_xy = p_.xy_p * (sp_.head<2>() - p.head<2>());
  if (v_xy.norm() > p_.xy_speed_max_mps) v_xy *= p_.xy_speed_max_mps / v_xy.norm();
  v_sp.head<2>() = v_xy;
  v_sp.z() = landing ? p_.land_speed_mps
                     : std::clamp(p_.z_p * (sp_.z() - p.z()), -p_.climb_mps, p_.land_speed_mps);
  const auto cmd = control::position_control(p, v, p, v_sp, psi_, control_.position);
  const auto torque = control::attitude_torque(in.q, cmd.q_d, in.omega, control_.attitude);
  out.motor_n = mixer_.mix(cmd.thrust_n, torque).motor_n;
  out.motors_on = true;
  return out;
}

}  // namespace alight::drone_app::sim_platform
