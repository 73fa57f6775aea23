#include "sim/world.hpp"

#include <algorithm>

namespace alight::sim {

namespace {

QuadrotorState start_state(const Scenario& s) {
  QuadrotorState q;
  q.p = Eigen::Vector3d(s.drone_start.x(), s.drone_start.y(), 0);
  q.q = Eigen::Quaterniond(Eigen::AngleAxisd(s.drone_start.z(), Eigen::Vector3d::UnitZ()));
  return q;
}

protocol::vrpn::FeedParams seeded(protocol::vrpn::FeedParams p, uint32_t seed) {
  p.seed = seed;
  return p;
}

}  // namespace

World::World(const Scenario& s, const common::CameraModel& camera,
             const common::MarkerLayout& layout, const common::CameraExtrinsics& mount)
    : sc_(s),
      mount_(mount),
      drone_(s.airframe, start_state(s)),
      vehicle_(s.vehicle),
      // Each noise source has its own stream, so changing one leaves the others as they were.
      imu_(s.imu, s.seed * 7919u + 1),
      camera_(true_camera(camera, s.camera_errors), layout, s.camera, s.seed * 7919u + 2),
      drone_feed_(seeded(s.mocap, s.seed * 7919u + 3)),
      ugv_feed_(seeded(s.mocap, s.seed * 7919u + 4)),
      rng_(s.seed * 7919u + 5),
      stamp_rng_(s.seed * 7919u + 7),
      drone_pivot_(s.drone_pivot.transform()),
      platform_pivot_(s.platform_pivot.transform()),
      next_frame_s_(1.0 / s.camera.rate_hz),
      wind_(s.wind, s.seed * 7919u + 10) {
  const auto true_mounting = true_mount(mount, s.camera_errors);
  T_body_cam_ = Eigen::Isometry3d::Identity();
  T_body_cam_.linear() = true_mounting.q_body_cam.toRotationMatrix();
  T_body_cam_.translation() = true_mounting.t_body_cam;
  if (s.camera.vibration_px > 0) {
    std::uniform_real_distribution<double> phase(0, 2 * M_PI);
    std::mt19937 rng(s.seed * 7919u + 11);
    vibration_phase_[0] = phase(rng);
    vibration_phase_[1] = phase(rng);
  }
  mocap_lost_.height_m = s.drone_mocap_lost_below_m;
  sonar_dead_.height_m = s.sonar_dead_below_m;
}

Surface World::surface_below() const {
  Surface s;
  const Eigen::Vector2d xy = drone_.state().p.head<2>();
  if (vehicle_.over_plate(xy)) {
    const auto& v = vehicle_.state();
    s.z = -vehicle_.params().plate_height_m;
    // The plate's velocity at the drone's point: its own plus the turn's.
    const Eigen::Vector2d r = xy - v.xy;
    s.v = v.velocity() + Eigen::Vector3d(-v.yaw_rate * r.y(), v.yaw_rate * r.x(), 0);
    s.yaw_rate = v.yaw_rate;
    s.platform = true;
  }
  return s;
}

Eigen::Isometry3d World::T_cam_target() const {
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  T_world_body.linear() = drone_.state().q.toRotationMatrix();
  T_world_body.translation() = drone_.state().p;
  return (T_world_body * T_body_cam_).inverse() * vehicle_.T_world_target();
}

Eigen::Isometry3d World::T_world_plate() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = vehicle_.plate_attitude().toRotationMatrix();
  T.translation() = vehicle_.state().plate_centre(vehicle_.params().plate_height_m);
  return T;
}

Eigen::Isometry3d World::T_platform_body_target() const {
  return (T_world_plate() * platform_pivot_).inverse() * vehicle_.T_world_target();
}

Eigen::Isometry3d World::T_cam_target_seen() const {
  const auto& c = sc_.camera;
  if (c.vibration_px <= 0) return T_cam_target();
  // A sway of RMS r pixels: amplitude sqrt(2) r, turning the camera about its x (the image
  // moves in y) and its y (it moves in x) by that over the focal length.
  const double a = std::sqrt(2.0) * c.vibration_px / camera_.camera().fx,
               w = 2 * M_PI * c.vibration_hz * t_;
  const Eigen::Matrix3d shake =
      (Eigen::AngleAxisd(a * std::sin(w + vibration_phase_[0]), Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(a * std::sin(1.13 * w + vibration_phase_[1]), Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  Eigen::Isometry3d T = T_cam_target();
  T.linear() = shake * T.linear();
  T.translation() = shake * T.translation();
  return T;
}

WorldStep World::step(const std::array<double, 4>& motor_n, double dt) {
  WorldStep out;
  const Surface below = surface_below();
  vehicle_.step(dt);
  Air air;
  air.wind = wind_.step(dt);
  if (sc_.ground_effect)
    air.thrust_gain = ground_effect_gain(below.z - drone_.state().p.z(), sc_.rotor_radius_m);
  if (sc_.thrust_loss_empty > 0) {
    air.thrust_gain *= 1 - sc_.thrust_loss_empty * (1 - std::clamp(battery_charge_, 0.0, 1.0));
  }
  out.contact = drone_.step(motor_n, dt, below, air);
  t_ += dt;
  const auto& d = drone_.state();
  // The rigid bodies' origins, which is what the mocap system tracks.
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  T_world_body.linear() = d.q.toRotationMatrix();
  T_world_body.translation() = d.p;
  const Eigen::Isometry3d drone_body = T_world_body * drone_pivot_;
  out.drone_mocap =
      drone_feed_.step(t_, drone_body.translation(), Eigen::Quaterniond(drone_body.linear()));
  mocap_lost_.update(surface_below().z - d.p.z(), d.v.z());
  if (mocap_lost_.struck) out.drone_mocap.reset();
  const Eigen::Isometry3d platform_body = T_world_plate() * platform_pivot_;
  out.ugv_mocap =
      ugv_feed_.step(t_, platform_body.translation(), Eigen::Quaterniond(platform_body.linear()));
  past_.push_back({t_, T_cam_target_seen()});
  while (!past_.empty() &&
         past_.front().t < t_ - sc_.camera.exposure_s - sc_.camera.readout_s - 1e-9)
    past_.pop_front();
  return out;
}

void World::imu(double dt, Eigen::Vector3d& gyro, Eigen::Vector3d& accel) {
  imu_.sample(drone_.state().w, drone_.specific_force(), dt, gyro, accel);
}

std::optional<double> World::sonar() {
  const double h = surface_below().z - drone_.state().p.z();
  const double echo = std::max(0.0, h + sc_.sonar_noise_m * unit_(rng_));
  sonar_dead_.update(echo, drone_.state().v.z());
  if (sonar_dead_.struck) return std::nullopt;
  return echo;
}

CameraShot World::capture() {
  CameraShot shot;
  shot.seq = frame_seq_++;
  // The middle row's, with a rolling shutter.
  shot.mid_exposure_s = t_ - sc_.camera.exposure_s / 2 - sc_.camera.readout_s / 2;
  shot.capture_time_s = shot.mid_exposure_s + sc_.stamp_offset_s;
  // Drawn only where asked for, so that the other scenarios' noise streams stay as they were.
  if (sc_.stamp_jitter_s > 0) shot.capture_time_s += sc_.stamp_jitter_s * stamp_unit_(stamp_rng_);
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(past_.size());
  for (const auto& p : past_) poses.push_back(p.T_cam_target);
  if (poses.empty()) poses.push_back(T_cam_target_seen());
  shot.image = camera_.capture(poses, shot.mid_exposure_s);
  next_frame_s_ += 1.0 / sc_.camera.rate_hz;
  return shot;
}

}  // namespace alight::sim
