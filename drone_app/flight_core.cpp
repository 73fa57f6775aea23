#include "drone_app/flight_core.hpp"

#include <algorithm>
#include <cmath>

#include "common/quaternion.hpp"

namespace alight::drone_app {

using mission::State;

namespace {
constexpr double kDescentOvershootM = 0.03;

// Beyond any of these a sample is not a measurement of this drone in a lab.
constexpr double kMaxPositionM = 1e4;
constexpr double kMaxSpeedMps = 100;
constexpr double kMaxRateRadS = 100;
constexpr double kMaxAccelMps2 = 500;
constexpr double kMaxSonarM = 100;
constexpr double kMaxHorizonS = 10;
constexpr double kMaxDtS = 1;
// A stamp this far after the cycle's time is no stamp of this clock, and would stay fresh for
// ever. Some lead is normal: a sample stamped by another thread may arrive between the cycle's
// start and its read, and the paced simulator's cycle time trails its clock when the machine
// is busy.
constexpr double kMaxFutureS = 1.0;
// MocapLost's descent: (m/s^2) per m/s of vertical speed error, its integral per second, and
// the acceleration it may ask. The integral is what lowers the thrust once the drone rests on
// something and cannot descend, so that the land detector sees it.
constexpr double kDescentSpeedGain = 2.0;
constexpr double kDescentIntegralGain = 2.0;
constexpr double kDescentMaxAccel = 4.0;
// Without any vertical speed (none from mocap before the loss, no sonar): a little under hover.
constexpr double kBlindDescentThrust = 0.97;
// Landing on contact: the descent goes on to this far below the plate as estimated when
// Touchdown began (touchdown_height_m under the drone then), so that it reaches a plate lower
// than estimated (when Touchdown began, the station's height of the plate was 12 and 23 cm
// high in two turning_platform seeds of 50: with 10 cm here the drone held over the plate
// until the timeout, then dropped) and, past a plate it has missed, comes down slowly towards
// the floor rather than dropping. The timeout bounds it.
constexpr double kContactBelowPlateM = 0.30;
// Contact in two steps, as PX4's land detector takes it. First a contact that may be one:
// pushing down with less than its weight, the accelerometer reading gravity (a drone in the
// air at that thrust reads less), for a moment. Descending at 0.2 m/s with the setpoint going
// on below, a drone held up by the plate commands under 0.9 of its hover thrust at once. But
// the ground effect a few centimetres over the plate holds a drone up in the air at the same
// thrust and accelerometer, still (in it, a rule on the vertical speed stopped the motors some
// 7 cm over the plate in the lab scenarios: a 1.1 m/s drop). So then the thrust is brought down to
// kPressThrust of hover at kPressRate a second, which no cushion holds up, and the contact is one
// once the drone stays still (its mocap height within kContactStillM) for kContactHoldS at that
// thrust.
constexpr control::LandDetector::Params kMaybeContact{
    .max_thrust_fraction = 0.92, .max_accel_error = 0.6, .max_rate_rad_s = 0.5, .hold_s = 0.15};
constexpr double kPressThrust = 0.7;
constexpr double kPressRate = 1.0;
constexpr double kContactHoldS = 0.25;
constexpr double kContactStillM = 0.005;

// Seconds from a to b; in doubles, so that no pair of stamps can overflow.
double seconds(int64_t a, int64_t b) { return (static_cast<double>(b) - static_cast<double>(a)) * 1e-9; }

// Every coefficient finite and within limit; NaN fails the comparison. One pass, one
// comparison a number: under emulation (the AR.Drone 2 tests run in QEMU, whose floating
// point is slow) every operation of the 200 Hz loop counts.
template <class V>
bool within(const V& v, double limit) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!(std::abs(v[i]) <= limit)) return false;
  }
  return true;
}
bool unit(const Eigen::Quaterniond& q) { return q.coeffs().allFinite() && q.norm() > 0.5 && q.norm() < 1.5; }

// States whose setpoint is an aim held over a place or a tracked target, where a steady
// offset from it is a push to integrate away.
bool holds_an_aim(State s) {
  return s == State::kHover || s == State::kTrackOnMocap || s == State::kAlign ||
         s == State::kDescend || s == State::kTouchdown;
}

bool not_after(int64_t t, int64_t now) { return seconds(now, t) <= kMaxFutureS; }
// A sample stamped at t is fresh at now: not older than max_age_s, nor from the future.
bool fresh(int64_t t, int64_t now, double max_age_s) {
  const double age = seconds(t, now);
  return age >= -kMaxFutureS && age <= max_age_s;
}

bool usable(const hal::PoseSample& p) {
  return within(p.p_world_body, kMaxPositionM) && unit(p.q_world_body) &&
         (!p.velocity_valid || within(p.v_world_body, kMaxSpeedMps));
}
bool usable(const hal::ImuSample& s) { return within(s.gyro, kMaxRateRadS) && within(s.accel, kMaxAccelMps2); }
// What the flight core reads of an answer: the prediction, its covariance and its horizon.
bool usable(const protocol::TargetState& t) {
  return within(t.predicted, kMaxPositionM) && within(t.covariance_diag, kMaxPositionM * kMaxPositionM) &&
         t.covariance_diag.minCoeff() >= 0 && std::abs(t.prediction_horizon_s) <= kMaxHorizonS;
}
bool usable(const TargetMocap& m) { return within(m.pose, kMaxPositionM) && within(m.v, kMaxSpeedMps); }
}  // namespace

FlightCore::FlightCore(const control::ControlConfig& control, const mission::Params& mission,
                       const FlightParams& flight)
    : c_(control),
      mp_(mission),
      fp_(flight),
      estimator_(control.estimator),
      mixer_(control.mixer),
      contact_(kMaybeContact) {}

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
    const double age = seconds(in.target->capture_time_ns, in.now_ns) - in.target->prediction_horizon_s;
    if (age > 0 && age < 1.0) t += age * in.target->predicted.segment<4>(4);
  }
  t[3] = common::wrap_angle(t[3]);
  return t;
}

double FlightCore::target_lead_s(const FlightInputs& in) const {
  if (!in.target || !in.target->filter_valid) return 0;
  const double lead =
      in.target->prediction_horizon_s - seconds(in.target->capture_time_ns, in.now_ns);
  return fp_.compensate_latency ? std::max(0.0, lead) : lead;
}

Eigen::Vector2d FlightCore::target_velocity(const FlightInputs& in) const {
  if (!in.target || !in.target->filter_valid) return Eigen::Vector2d::Zero();
  return in.target->predicted.segment<2>(4);
}

TargetMocap to_target_mocap(const hal::PoseSample& p, const TargetMarkerOffset& marker) {
  TargetMocap m;
  m.time_ns = p.time_ns;
  const Eigen::Vector3d at =
      p.p_world_body + p.q_world_body * Eigen::Vector3d(marker.xy_m.x(), marker.xy_m.y(), 0);
  double psi = common::yaw_of(p.q_world_body);
  if (marker.yaw_rad != 0) {
    // The turn as the world sees it: of the opposite sign for a body whose z points up.
    const Eigen::Vector3d a = p.q_world_body * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d b =
        p.q_world_body *
        (Eigen::AngleAxisd(marker.yaw_rad, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitX());
    psi = common::wrap_angle(psi + std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x()));
  }
  m.pose = Eigen::Vector4d(at.x(), at.y(), at.z(), psi);
  if (p.velocity_valid) m.v = p.v_world_body.head<2>();
  return m;
}

const TargetMocap* FlightCore::platform_mocap(const FlightInputs& in) const {
  if (!in.target_mocap || !fresh(in.target_mocap->time_ns, in.now_ns, fp_.mocap_timeout_s)) return nullptr;
  return &*in.target_mocap;
}

const FlightInputs& FlightCore::usable(const FlightInputs& raw, std::string_view& fault) {
  namespace fc = alight::drone_app;
  const int64_t now = raw.now_ns;
  const bool imu_ok = !raw.imu || (fc::usable(*raw.imu) && not_after(raw.imu->time_ns, now));
  const bool pose_ok = !raw.pose || (fc::usable(*raw.pose) && not_after(raw.pose->time_ns, now));
  const bool sonar_ok = !raw.altitude || (raw.altitude->height_m >= 0 && raw.altitude->height_m <= kMaxSonarM &&
                                          not_after(raw.altitude->time_ns, now));
  const bool battery_ok = !raw.battery || (std::isfinite(raw.battery->volts) && std::isfinite(raw.battery->fraction));
  const bool target_ok = !raw.target || (fc::usable(*raw.target) && not_after(raw.target->capture_time_ns, now));
  const bool platform_ok = !raw.target_mocap || (fc::usable(*raw.target_mocap) && not_after(raw.target_mocap->time_ns, now));
  const bool link_ok = raw.link_down_s >= 0;
  // The common case costs no copy.
  if (imu_ok && pose_ok && sonar_ok && battery_ok && target_ok && platform_ok && link_ok) {
    if (raw.pose) last_pose_ = raw.pose;
    return raw;
  }
  scratch_ = raw;
  FlightInputs& in = scratch_;
  if (!imu_ok) {
    in.imu.reset();
    fault = "unusable IMU sample ignored";
  }
  if (!pose_ok) {
    in.pose = last_pose_;
    fault = "unusable mocap pose ignored: flying on the last good one";
  }
  if (in.pose) last_pose_ = in.pose;
  if (!sonar_ok) {
    in.altitude.reset();
    fault = "unusable sonar echo ignored";
  }
  if (!battery_ok) in.battery.reset();
  if (!target_ok) {
    in.target.reset();
    fault = "unusable target state ignored";
  }
  if (!platform_ok) {
    in.target_mocap.reset();
    fault = "unusable platform pose ignored";
  }
  // Not a number of seconds the link has been down: take it as down for long.
  if (!link_ok) in.link_down_s = std::isnan(in.link_down_s) ? 1e9 : 0;
  return in;
}

void FlightCore::track_contact(const FlightInputs& in, bool pose_fresh, double dt) {
  if (state_ != State::kTouchdown || !mp_.land_on_contact || !in.imu) return;
  control::LandDetector::Sample s;
  s.thrust_fraction = thrust_fraction_;
  s.specific_force = in.imu->accel.norm();
  s.rate_rad_s = in.imu->gyro.norm();
  if (contact_.update(s, dt) && press_ < 0) press_ = thrust_fraction_;
  // Still: within kContactStillM of where it was when it last moved that far.
  if (!pose_fresh || press_ < 0) {
    still_s_ = 0;
  } else if (std::abs(in.pose->p_world_body.z() - still_z_) > kContactStillM || still_s_ == 0) {
    still_z_ = in.pose->p_world_body.z();
    still_s_ = dt;
  } else {
    still_s_ += dt;
  }
}

void FlightCore::track_vertical_speed(const FlightInputs& in, bool pose_fresh, bool sonar_fresh, double dt) {
  if (pose_fresh && in.pose->velocity_valid) vz_.reset(in.pose->v_world_body.z());
  // The rest is needed only where a landing in place looks for the ground, and costs time the
  // emulated AR.Drone 2 loop does not have to spare.
  if (state_ != State::kLandInPlace && state_ != State::kMocapLost) return;
  if (!(pose_fresh && in.pose->velocity_valid) && in.imu && estimator_ready_) {
    vz_.predict((estimator_.attitude() * in.imu->accel).z() + c_.position.gravity, dt);
  }
  if (sonar_fresh) vz_.sonar(in.altitude->time_ns, in.altitude->height_m);
  if (in.imu) {
    control::LandDetector::Sample s;
    s.thrust_fraction = thrust_fraction_;
    s.vz_known = vz_.valid();
    s.vz_mps = vz_.vz();
    s.specific_force = in.imu->accel.norm();
    s.rate_rad_s = in.imu->gyro.norm();
    land_.update(s, dt);
  }
}

double FlightCore::landing_budget_s() const {
  const double height = last_pose_ ? std::max(0.0, -last_pose_->p_world_body.z()) : mp_.hover_altitude_m;
  const double rate = std::min(fp_.land_in_place_rate_mps, fp_.mocap_lost_descent_mps);
  return 2.0 * (height + 0.5) / rate + 10.0;
}

control::ThrustCommand FlightCore::mocap_lost_descent(const Eigen::Quaterniond& q, double dt) {
  control::ThrustCommand cmd;
  const double weight = c_.position.mass_kg * c_.position.gravity;
  if (vz_.valid()) {
    // z is down: a positive acceleration is a faster fall. The rotors push along body -z, so
    // a tilted drone needs more thrust for the same vertical force.
    const double error = fp_.mocap_lost_descent_mps - vz_.vz();
    descent_integral_ = std::clamp(descent_integral_ + kDescentIntegralGain * error * dt, -kDescentMaxAccel, kDescentMaxAccel);
    const double a_z = std::clamp(kDescentSpeedGain * error + descent_integral_, -kDescentMaxAccel, kDescentMaxAccel);
    const double cos_tilt = std::max(0.7, -(q * Eigen::Vector3d(0, 0, -1)).z());
    cmd.thrust_n = c_.position.mass_kg * (c_.position.gravity - a_z) / cos_tilt;
  } else {
    cmd.thrust_n = kBlindDescentThrust * weight;
  }
  cmd.thrust_n = std::clamp(cmd.thrust_n, c_.position.min_thrust_n, c_.position.max_thrust_n);
  cmd.q_d = common::from_yaw(common::yaw_of(q));
  return cmd;
}

mission::Inputs FlightCore::mission_inputs(const FlightInputs& in, bool pose_fresh, bool sonar_fresh, double dt) {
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
  const double since_detection = detected_once_ ? seconds(last_detection_ns_, in.now_ns) : 1e9;
  m.target_fresh = detected_once_ && fresh(last_detection_ns_, in.now_ns, fp_.target_timeout_s);
  m.target_lost_s = since_detection;
  m.filter_converged = in.target && in.target->filter_valid &&
                       std::sqrt(std::max(in.target->covariance_diag[0], in.target->covariance_diag[1])) < fp_.filter_sigma_ok_m;
  if (const TargetMocap* platform = platform_mocap(in); m.filter_converged && platform) {
    const auto t = target_now(in);
    m.filter_converged = t && (t->head<2>() - platform->pose.head<2>()).norm() < fp_.filter_agree_m;
  }
  view_angle_rad_ = M_PI / 2;
  if (in.pose) {
    const Eigen::Vector3d& p = in.pose->p_world_body;
    m.altitude_m = -p.z();
    if (const auto t = target_now(in)) {
      m.horizontal_error_m = (p.head<2>() - t->head<2>()).norm();
      m.height_over_target_m = t->z() - p.z();
      const Eigen::Vector3d in_body = in.pose->q_world_body.conjugate() * (t->head<3>() - p);
      view_angle_rad_ = std::atan2(in_body.head<2>().norm(), in_body.z());
    } else {
      m.height_over_target_m = m.altitude_m;
    }
  }
  horizontal_error_m_ = m.horizontal_error_m;
  aligned_for_s_ = m.horizontal_error_m < mp_.align_error_m ? aligned_for_s_ + dt : 0;
  m.aligned_for_s = aligned_for_s_;
  // A stale echo says nothing of the height now: the sonar may have stopped near the ground.
  // Near the ground is not on it: a drone that stopped its motors a few centimetres up, still
  // descending, would drop the rest of the way.
  const bool near = sonar_fresh ? in.altitude->height_m < fp_.ground_height_m : pose_fresh && m.altitude_m < fp_.ground_height_m;
  const bool still = !vz_.valid() || std::abs(vz_.vz()) < land_.params().max_vz_mps;
  m.on_ground = (near && still) || land_.landed();
  m.contact = press_ >= 0 && press_ <= kPressThrust && still_s_ >= kContactHoldS;
  m.search_tries = search_tries_;
  m.numeric_fault = numeric_fault_;
  m.landing_overdue = (state_ == State::kLandInPlace || state_ == State::kMocapLost) && time_in_state_s_ > landing_budget_s_;
  return m;
}

FlightOutputs FlightCore::step(const FlightInputs& raw, double dt) {
  FlightOutputs out;
  if (!(dt >= 0 && dt <= kMaxDtS)) {
    dt = 0;
    out.fault = "unusable cycle time ignored";
  }
  const FlightInputs& in = usable(raw, out.fault);
  const bool pose_fresh = in.pose && fresh(in.pose->time_ns, in.now_ns, fp_.mocap_timeout_s);
  const bool sonar_fresh = in.altitude && fresh(in.altitude->time_ns, in.now_ns, fp_.sonar_timeout_s);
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
  track_vertical_speed(in, pose_fresh, sonar_fresh, dt);
  track_contact(in, pose_fresh, dt);
  const auto m = mission_inputs(in, pose_fresh, sonar_fresh, dt);
  out.not_ready = !m.mocap_fresh  ? "no fresh mocap pose of the drone"
                  : !m.link_up    ? "the ground station link is down"
                  : !in.imu       ? "no IMU sample"
                  : m.motor_fault ? "the motors report a fault"
                                  : "";
  if (const auto t = mission::next(state_, m, mp_)) {
    if (t->to == State::kSearch) ++search_tries_;
    if (t->to == State::kAlign || t->to == State::kDescend) search_tries_ = 0;
    state_ = t->to;
    time_in_state_s_ = 0;
    out.transition = t;
    land_.reset();
    contact_.reset();
    still_s_ = 0;
    press_ = -1;
    descent_integral_ = 0;
    if (state_ == State::kLandInPlace || state_ == State::kMocapLost) landing_budget_s_ = landing_budget_s();
    // Each state starts from where the drone is.
    if (in.pose) {
      hold_ = in.pose->p_world_body;
      setpoint_ = hold_;
      hold_psi_ = common::yaw_of(in.pose->q_world_body);
    }
    // The pattern flies about the marker where the platform's mocap (or else the estimate)
    // put it when it began: a static marker.
    if (state_ == State::kCalibrate) {
      if (const TargetMocap* platform = platform_mocap(in)) {
        calibration_centre_ = platform->pose.head<3>();
      } else if (const auto t = target_now(in)) {
        calibration_centre_ = t->head<3>();
      } else {
        calibration_centre_ = hold_ + Eigen::Vector3d(0, 0, mp_.hover_altitude_m);
      }
    }
  } else {
    time_in_state_s_ += dt;
  }
  out.state = state_;
  const auto target = target_now(in);
  if (target) last_target_ = target;

  // Setpoints of each state (world frame, z down). While following the target, its predicted
  // velocity is the velocity setpoint: with none, a platform at speed v would be trailed by
  // kv v / kx (13 cm at paper_moving's 0.15 m/s, a speed of ours).
  Eigen::Vector3d p_d = hold_;
  Eigen::Vector3d v_d = Eigen::Vector3d::Zero();
  // How far the aim is ahead of the target as it is now: the N-step prediction's lead that
  // the answer's age has not used up. The integral action aims at the target now, so that it
  // does not take out the lead the prediction gives the paper's law.
  Eigen::Vector2d aim_lead = Eigen::Vector2d::Zero();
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
        aim_lead = target_lead_s(in) * v_d.head<2>();
      }
      p_d.z() = std::min(hold_.z(), hover_z);  // at least the hover altitude (z is down)
      break;
    case State::kAlign:
      if (last_target_) p_d.head<2>() = last_target_->head<2>();
      v_d.head<2>() = target_velocity(in);
      aim_lead = target_lead_s(in) * v_d.head<2>();
      p_d.z() = std::min(hold_.z(), hover_z);  // at least the hover altitude (z is down)
      break;
    case State::kDescend:
    case State::kTouchdown: {
      if (last_target_) p_d.head<2>() = last_target_->head<2>();
      v_d.head<2>() = target_velocity(in);
      aim_lead = target_lead_s(in) * v_d.head<2>();
      const double touch_z = last_target_ ? last_target_->z() - mp_.touchdown_height_m : 0.0;
      // The descent aims a little below the touchdown height so that it crosses it rather than
      // creeping up to it for ever; Touchdown then holds at the height itself.
      const double floor_z = state_ == State::kTouchdown ? touch_z : touch_z + kDescentOvershootM;
      // As PX4's precision landing does, the descent waits while the drone is off the target,
      // so the marker stays in a view that narrows as it comes down; and it slows, then waits,
      // as the marker nears the image's edge.
      const double pause_rad = fp_.descent_pause_view_deg * common::kRadPerDeg;
      const double view_share =
          pause_rad > 0 ? std::clamp(2.0 - 2.0 * view_angle_rad_ / pause_rad, 0.0, 1.0) : 1.0;
      const double rate = horizontal_error_m_ <= fp_.descent_pause_error_m
                              ? view_share * fp_.descent_rate_mps
                              : 0.0;
      if (state_ == State::kTouchdown && mp_.land_on_contact) {
        // On down at the descent's rate, whatever the error: the marker may leave the view
        // this close, and the last few centimetres fly on the prediction.
        const double floor = hold_.z() + mp_.touchdown_height_m + kContactBelowPlateM;
        setpoint_.z() = std::min(floor, setpoint_.z() + fp_.descent_rate_mps * dt);
        if (setpoint_.z() < floor) v_d.z() = fp_.descent_rate_mps;
      } else {
        setpoint_.z() =
            state_ == State::kTouchdown ? floor_z : std::min(floor_z, setpoint_.z() + rate * dt);
        if (state_ == State::kDescend && setpoint_.z() < floor_z) v_d.z() = rate;
      }
      p_d.z() = setpoint_.z();
      break;
    }
    case State::kCalibrate: {
      const auto pt = mission::pattern_at(mp_.calibration, time_in_state_s_);
      p_d.head<2>() = calibration_centre_.head<2>() + pt.offset;
      p_d.z() = calibration_centre_.z() - pt.height_m;
      v_d.head<2>() = pt.velocity;
      psi_d = hold_psi_ + pt.yaw_offset_rad;
      break;
    }
    case State::kTargetLost:
      if (last_target_) p_d.head<2>() = last_target_->head<2>();
      break;
    case State::kSearch:
      // Climbing over where the platform went: a moving platform's own mocap pose, so that the
      // climb follows it instead of standing over the place where it was last seen while it
      // drives away (the station's prediction has coasted since then); else the prediction.
      setpoint_.z() = std::max(hold_.z() - fp_.search_climb_m, setpoint_.z() - fp_.climb_rate_mps * dt);
      p_d = setpoint_;
      if (const TargetMocap* platform = platform_mocap(in); in.moving_platform && platform) {
        p_d.head<2>() = platform->pose.head<2>();
        v_d.head<2>() = platform->v;
      } else if (last_target_) {
        p_d.head<2>() = last_target_->head<2>();
      }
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
  numeric_fault_ = false;
  if (!fly || (!pose_fresh && !level_descent)) {
    // Motors off, or nothing to fly on (a stale pose is the MocapLost state's business).
    out.motors_on = fly && state_ == State::kArmed;
    thrust_fraction_ = 0;
    if (!fly) position_integral_.setZero();
    return out;
  }
  if (!estimator_.attitude().coeffs().allFinite()) estimator_ready_ = false;  // starts again on the next sample
  const Eigen::Quaterniond q = c_.attitude_from_mocap && pose_fresh ? in.pose->q_world_body
                               : estimator_ready_                   ? estimator_.attitude()
                                                                    : Eigen::Quaterniond::Identity();
  const Eigen::Vector3d w = in.imu && estimator_ready_ ? estimator_.rate(in.imu->gyro) : Eigen::Vector3d::Zero();
  control::ThrustCommand cmd;
  if (level_descent) {
    cmd = mocap_lost_descent(q, dt);
  } else {
    const Eigen::Vector3d v = in.pose->velocity_valid ? in.pose->v_world_body : Eigen::Vector3d::Zero();
    const Eigen::Vector3d a_i(position_integral_.x(), position_integral_.y(), 0);
    cmd = control::position_control(in.pose->p_world_body, v, p_d, v_d, psi_d, c_.position, a_i);
    if (press_ >= 0) {
      press_ = std::max(kPressThrust, press_ - kPressRate * dt);
      cmd.thrust_n = std::min(cmd.thrust_n, press_ * c_.position.mass_kg * c_.position.gravity);
    }
    const Eigen::Vector2d error = (in.pose->p_world_body - p_d).head<2>() + aim_lead;
    if (fp_.position_ki > 0 && holds_an_aim(state_) &&
        error.norm() < fp_.position_integral_zone_m && !cmd.saturated) {
      position_integral_ -= fp_.position_ki * dt * error;
      const double n = position_integral_.norm();
      if (n > fp_.position_integral_max_mps2)
        position_integral_ *= fp_.position_integral_max_mps2 / n;
    }
  }
  auto mixed = mixer_.mix(cmd.thrust_n, control::attitude_torque(q, cmd.q_d, w, c_.attitude));
  const auto finite = [](const std::array<double, 4>& f) { return std::all_of(f.begin(), f.end(), [](double x) { return std::isfinite(x); }); };
  if (!finite(mixed.motor_n) || !std::isfinite(cmd.thrust_n)) {
    numeric_fault_ = true;
    out.fault = "non-finite command replaced by the level descent";
    cmd = mocap_lost_descent(q, 0);
    mixed = mixer_.mix(cmd.thrust_n, control::attitude_torque(q, cmd.q_d, w, c_.attitude));
    // Even the attitude law gives no number (a broken configuration): level thrust alone.
    if (!finite(mixed.motor_n)) mixed = mixer_.mix(kBlindDescentThrust * c_.position.mass_kg * c_.position.gravity, Eigen::Vector3d::Zero());
    if (!finite(mixed.motor_n)) mixed.motor_n.fill(kBlindDescentThrust * c_.position.mass_kg * c_.position.gravity / 4);
  }
  out.motor_n = mixed.motor_n;
  out.motors_on = true;
  thrust_fraction_ = cmd.thrust_n / (c_.position.mass_kg * c_.position.gravity);
  return out;
}

}  // namespace alight::drone_app
