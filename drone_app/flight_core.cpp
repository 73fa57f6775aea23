#include "drone_app/flight_core.hpp"

#include <cmath>

#include "common/quaternion.hpp"

namespace alight::drone_app {

using mission::State;

namespace {
constexpr double kDescentOvershootM = 0.03;
}  // namespace

FlightCore::FlightCore(const control::ControlConfig& control, const mission::Params& mission, const FlightParams& flight)
    : c_(control), mp_(mission), fp_(flight), estimator_(control.estimator), mixer_(control.mixer) {}

std::optional<Eigen::Vector4d> FlightCore::target_now(const FlightInputs& in) const {
  if (!in.target || !in.target->filter_valid) return std::nullopt;
  // A filter that has just started, or started over after a long miss, sits near its preset
  // guess with a large covariance: nothing to fly to.
  if (std::sqrt(std::max(in.target->covariance_diag[0], in.target->covariance_diag[1])) > fp_.trust_sigma_m)
    return std::nullopt;
  Eigen::Vector4d t = in.target->predicted.head<4>();
  if (fp_.compensate_latency) {
    // The prediction leads the frame's capture by prediction_horizon_s; it is now later than
    // that by the age of the answer: move it on with its own velocities.
    const double age = (in.now_ns - in.target->capture_time_ns) * 1e-9 - in.target->prediction_horizon_s;
    if (age > 0 && age < 1.0) t += age * in.target->predicted.segment<4>(4);
  }
  t[3] = common::wrap_angle(t[3]);
  return t;
}

Eigen::Vector2d FlightCore::target_velocity(const FlightInputs& in) const {
  if (!in.target || !in.target->filter_valid) return Eigen::Vector2d::Zero();
  return in.target->predicted.segment<2>(4);
}

TargetMocap to_target_mocap(const hal::PoseSample& p) {
  TargetMocap m;
  m.time_ns = p.time_ns;
  m.pose = Eigen::Vector4d(p.p_world_body.x(), p.p_world_body.y(), p.p_world_body.z(), common::yaw_of(p.q_world_body));
  if (p.velocity_valid) m.v = p.v_world_body.head<2>();
  return m;
}

const TargetMocap* FlightCore::platform_mocap(const FlightInputs& in) const {
  if (!in.target_mocap || (in.now_ns - in.target_mocap->time_ns) * 1e-9 > fp_.mocap_timeout_s) return nullptr;
  return &*in.target_mocap;
}

mission::Inputs FlightCore::mission_inputs(const FlightInputs& in, bool pose_fresh, double dt) {
  mission::Inputs m;
  m.time_in_state_s = time_in_state_s_;
  m.start = in.start;
  m.land = in.land;
  m.abort = in.abort;
  m.kill = in.kill;
  m.motor_fault = in.motor_fault;
  m.mocap_fresh = pose_fresh;
  m.link_up = in.link_up;
  m.link_down_s = in.link_down_s;
  m.battery_low = in.battery_low;
  m.ready_to_arm = m.mocap_fresh && in.link_up && in.imu.has_value();
  m.moving_platform = in.moving_platform;
  // Freshness is the age of the newest detection, not the flag of the newest answer: one
  // frame without the marker is not a lost target.
  if (in.target && in.target->detected && (!detected_once_ || in.target->capture_time_ns > last_detection_ns_)) {
    last_detection_ns_ = in.target->capture_time_ns;
    detected_once_ = true;
  }
  const double since_detection = detected_once_ ? (in.now_ns - last_detection_ns_) * 1e-9 : 1e9;
  m.target_fresh = since_detection <= fp_.target_timeout_s;
  m.target_lost_s = since_detection;
  m.filter_converged = in.target && in.target->filter_valid &&
                       std::sqrt(std::max(in.target->covariance_diag[0], in.target->covariance_diag[1])) < fp_.filter_sigma_ok_m;
  if (const TargetMocap* platform = platform_mocap(in); m.filter_converged && platform) {
    const auto t = target_now(in);
    m.filter_converged = t && (t->head<2>() - platform->pose.head<2>()).norm() < fp_.filter_agree_m;
  }
  if (in.pose) {
    const Eigen::Vector3d& p = in.pose->p_world_body;
    m.altitude_m = -p.z();
    if (const auto t = target_now(in)) {
      m.horizontal_error_m = (p.head<2>() - t->head<2>()).norm();
      m.height_over_target_m = t->z() - p.z();
    } else {
      m.height_over_target_m = m.altitude_m;
    }
  }
  horizontal_error_m_ = m.horizontal_error_m;
  aligned_for_s_ = m.horizontal_error_m < mp_.align_error_m ? aligned_for_s_ + dt : 0;
  m.aligned_for_s = aligned_for_s_;
  m.on_ground = in.altitude ? in.altitude->height_m < fp_.ground_height_m : m.altitude_m < fp_.ground_height_m;
  m.search_tries = search_tries_;
  return m;
}

FlightOutputs FlightCore::step(const FlightInputs& in, double dt) {
  FlightOutputs out;
  const bool pose_fresh = in.pose && (in.now_ns - in.pose->time_ns) * 1e-9 <= fp_.mocap_timeout_s;
  if (in.imu) {
    // A fresh mocap attitude always corrects the estimate (it is the only heading reference);
    // attitude_from_mocap decides which of the two the laws fly on.
    const Eigen::Quaterniond* q_mocap = pose_fresh ? &in.pose->q_world_body : nullptr;
    if (!estimator_ready_) {
      estimator_.reset(in.imu->accel, q_mocap);
      estimator_ready_ = true;
    } else {
      estimator_.update(in.imu->gyro, in.imu->accel, q_mocap, dt);
    }
  }
  const auto m = mission_inputs(in, pose_fresh, dt);
  if (const auto t = mission::next(state_, m, mp_)) {
    if (t->to == State::kSearch) ++search_tries_;
    if (t->to == State::kAlign || t->to == State::kDescend) search_tries_ = 0;
    state_ = t->to;
    time_in_state_s_ = 0;
    out.transition = t;
    // Each state starts from where the drone is.
    if (in.pose) {
      hold_ = in.pose->p_world_body;
      setpoint_ = hold_;
      hold_psi_ = common::yaw_of(in.pose->q_world_body);
    }
  } else {
    time_in_state_s_ += dt;
  }
  out.state = state_;
  const auto target = target_now(in);
  if (target) last_target_ = target;

  // Setpoints of each state (world frame, z down). While following the target, its predicted
  // velocity is the velocity setpoint: with none, a platform at speed v would be trailed by
  // kv v / kx (13 cm at the paper's 0.15 m/s).
  Eigen::Vector3d p_d = hold_;
  Eigen::Vector3d v_d = Eigen::Vector3d::Zero();
  double psi_d = hold_psi_;
  bool fly = mission::motors_allowed(state_);
  bool level_descent = false;
  const double hover_z = -mp_.hover_altitude_m;
  switch (state_) {
    case State::kArmed:
      fly = false;  // idle: spinning at minimum, not flying
      break;
    case State::kTakingOff:
      setpoint_.z() = std::max(hover_z, setpoint_.z() - fp_.climb_rate_mps * dt);
      p_d = setpoint_;
      // A ramp followed without its rate trails it by kv v / kx (0.37 m at 0.5 m/s).
      if (setpoint_.z() > hover_z) v_d.z() = -fp_.climb_rate_mps;
      break;
    case State::kHover:
    case State::kLinkLost:
    case State::kAbort:
      p_d = hold_;
      if (state_ == State::kHover) p_d.z() = hover_z;
      break;
    case State::kTrackOnMocap:
      if (const TargetMocap* platform = platform_mocap(in)) {
        p_d.head<2>() = platform->pose.head<2>();
        v_d.head<2>() = platform->v;
      } else if (last_target_) {
        p_d.head<2>() = last_target_->head<2>();
        v_d.head<2>() = target_velocity(in);
      }
      p_d.z() = std::min(hold_.z(), hover_z);  // at least the hover altitude (z is down)
      break;
    case State::kAlign:
      if (last_target_) p_d.head<2>() = last_target_->head<2>();
      v_d.head<2>() = target_velocity(in);
      p_d.z() = std::min(hold_.z(), hover_z);  // at least the hover altitude (z is down)
      break;
    case State::kDescend:
    case State::kTouchdown: {
      if (last_target_) p_d.head<2>() = last_target_->head<2>();
      v_d.head<2>() = target_velocity(in);
      const double touch_z = last_target_ ? last_target_->z() - mp_.touchdown_height_m : 0.0;
      // The descent aims a little below the touchdown height so that it crosses it rather than
      // creeping up to it for ever; Touchdown then holds at the height itself.
      const double floor_z = state_ == State::kTouchdown ? touch_z : touch_z + kDescentOvershootM;
      // As PX4's precision landing does, the descent waits while the drone is off the target,
      // so the marker stays in a view that narrows as it comes down.
      const double rate = horizontal_error_m_ <= fp_.descent_pause_error_m ? fp_.descent_rate_mps : 0.0;
      setpoint_.z() = state_ == State::kTouchdown ? floor_z : std::min(floor_z, setpoint_.z() + rate * dt);
      p_d.z() = setpoint_.z();
      if (state_ == State::kDescend && setpoint_.z() < floor_z) v_d.z() = rate;
      break;
    }
    case State::kTargetLost:
      if (last_target_) p_d.head<2>() = last_target_->head<2>();
      break;
    case State::kSearch:
      // Climbing over where the prediction says the platform went.
      setpoint_.z() = std::max(hold_.z() - fp_.search_climb_m, setpoint_.z() - fp_.climb_rate_mps * dt);
      p_d = setpoint_;
      if (last_target_) p_d.head<2>() = last_target_->head<2>();
      break;
    case State::kBatteryLow:
    case State::kLandInPlace:
      setpoint_.z() += fp_.land_in_place_rate_mps * dt;
      p_d = setpoint_;
      break;
    case State::kMocapLost:
      level_descent = true;
      break;
    default:
      break;
  }
  if (fp_.follow_target_heading && last_target_ &&
      (state_ == State::kAlign || state_ == State::kDescend || state_ == State::kTouchdown)) {
    psi_d = (*last_target_)[3];
  }
  out.p_d = p_d;
  out.psi_d = psi_d;
  if (!fly || (!pose_fresh && !level_descent)) {
    // Motors off, or nothing to fly on (a stale pose is the MocapLost state's business).
    out.motors_on = fly && state_ == State::kArmed;
    return out;
  }
  const Eigen::Quaterniond q = c_.attitude_from_mocap && pose_fresh ? in.pose->q_world_body : estimator_.attitude();
  const Eigen::Vector3d w = in.imu ? estimator_.rate(in.imu->gyro) : Eigen::Vector3d::Zero();
  control::ThrustCommand cmd;
  if (level_descent) {
    // No position: stay level and lose height slowly (a little under hover thrust).
    cmd.thrust_n = 0.9 * c_.position.mass_kg * c_.position.gravity;
    cmd.q_d = common::from_yaw(common::yaw_of(q));
  } else {
    const Eigen::Vector3d v = in.pose->velocity_valid ? in.pose->v_world_body : Eigen::Vector3d::Zero();
    cmd = control::position_control(in.pose->p_world_body, v, p_d, v_d, psi_d, c_.position);
  }
  const auto mixed = mixer_.mix(cmd.thrust_n, control::attitude_torque(q, cmd.q_d, w, c_.attitude));
  out.motor_n = mixed.motor_n;
  out.motors_on = true;
  return out;
}

}  // namespace alight::drone_app
