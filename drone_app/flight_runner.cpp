#include "drone_app/flight_runner.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "common/quaternion.hpp"
#include "common/realtime.hpp"
#include "drone_app/image_frame_builder.hpp"

namespace alight::drone_app {

TargetMarkerOffset target_marker_offset(const std::vector<double>& xy_m, double yaw_deg) {
  return {Eigen::Vector2d(xy_m.at(0), xy_m.at(1)), yaw_deg * common::kRadPerDeg};
}

FlightRunner::FlightRunner(hal::Platform& platform, FlightCore& core, protocol::LinkClient& link,
                           RunnerParams params)
    : hw_(platform),
      core_(core),
      link_(link),
      p_(params),
      marker_(target_marker_offset(p_.target_marker_offset_m, p_.target_marker_yaw_deg)) {}

FlightRunner::~FlightRunner() { stop(); }

void FlightRunner::start() {
  running_ = true;
  control_done_ = false;
  control_thread_ = std::thread([this] { control_loop(); });
  camera_thread_ = std::thread([this] { camera_loop(); });
  report_thread_ = std::thread([this] { report_loop(); });
}

void FlightRunner::stop() {
  if (!running_.exchange(false)) return;
  if (control_thread_.joinable()) control_thread_.join();
  if (camera_thread_.joinable()) camera_thread_.join();
  if (report_thread_.joinable()) report_thread_.join();
  hw_.motors.disarm();
  const auto s = loop_stats();
  spdlog::info("control loop: {} cycles at {:.2f} Hz, jitter p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us, {} overruns, {} "
               "deadlines skipped",
               s.cycles, s.achieved_rate_hz, s.jitter_p50_ns / 1e3, s.jitter_p99_ns / 1e3, s.jitter_max_ns / 1e3,
               s.overruns, s.skipped);
}

void FlightRunner::on_target(const protocol::TargetState& t) {
  std::lock_guard lock(mu_);
  target_ = t;
  target_received_ns_ = hw_.clock.now().count();
}

void FlightRunner::on_command(const protocol::Command& c) {
  // A kill goes ahead of everything: the motors stop here, on the link's thread, this instant,
  // and cannot be armed again whatever the loop is in the middle of.
  if (c.kind == protocol::CommandKind::kKill) hw_.motors.kill();
  link_.send(commands_.accept(c, start_refused()));
}

void FlightRunner::on_link(bool up) {
  if (link_up_.exchange(up) && !up) link_down_since_ns_ = hw_.clock.now().count();
}

protocol::CommandAck FlightRunner::start_mission() {
  protocol::Command start;
  start.kind = protocol::CommandKind::kStartMission;
  return commands_.accept(start, start_refused());
}

std::string FlightRunner::start_refused() const {
  const auto state = state_.load();
  if (state != mission::State::kIdle)
    return fmt::format("the mission is under way ({})", mission::name(state));
  std::lock_guard lock(mu_);
  return std::string(not_ready_);
}

Eigen::Vector3d FlightRunner::setpoint() const {
  std::lock_guard lock(mu_);
  return setpoint_;
}

common::LoopStats FlightRunner::loop_stats() const {
  std::lock_guard lock(mu_);
  return loop_stats_;
}

protocol::Telemetry FlightRunner::telemetry(const common::LoopStats& s,
                                            const std::optional<hal::BatterySample>& battery) const {
  protocol::Telemetry t;
  t.time_ns = hw_.clock.now().count();
  t.mission_phase = static_cast<uint8_t>(state_.load());
  t.phase_name = std::string(mission::name(state_));
  t.last_transition = last_reason_;
  t.loop_rate_hz = static_cast<float>(s.achieved_rate_hz);
  t.loop_jitter_p50_us = static_cast<float>(s.jitter_p50_ns / 1e3);
  t.loop_jitter_p99_us = static_cast<float>(s.jitter_p99_ns / 1e3);
  t.loop_jitter_max_us = static_cast<float>(s.jitter_max_ns / 1e3);
  t.loop_overruns = static_cast<uint32_t>(s.overruns);
  if (battery) {
    t.battery_v = static_cast<float>(battery->volts);
    t.battery_fraction = static_cast<float>(battery->fraction);
  }
  t.link_rtt_ms = static_cast<float>(link_rtt_ns_ / 1e6);
  return t;
}

void FlightRunner::control_loop() {
  if (p_.realtime_priority > 0) {
    // Before the loop: asking and logging allocate, the loop must not.
    const auto problem = common::make_realtime(p_.realtime_priority, p_.lock_memory);
    if (problem.empty()) {
      spdlog::info("control loop: SCHED_FIFO priority {}{}", p_.realtime_priority, p_.lock_memory ? ", memory locked" : "");
    } else {
      spdlog::warn("control loop: {}; running with normal scheduling", problem);
    }
  }
  common::FixedRateLoop loop(hw_.clock, common::from_seconds(1.0 / p_.loop_rate_hz));
  while (running_) {
    const auto tick = loop.wait_next();
    FlightInputs in;
    in.now_ns = tick.woke.count();
    in.imu = hw_.imu.latest();
    in.pose = hw_.pose.latest();
    if (p_.pose_at_stamp && in.pose) {
      std::lock_guard lock(poses_mu_);
      poses_.add(*in.pose);
    }
    if (hw_.target) {
      if (const auto t = hw_.target->latest()) {
        in.target_mocap = to_target_mocap(*t, marker_);
        if (p_.pose_at_stamp) {
          std::lock_guard lock(poses_mu_);
          target_poses_.add(*t);
        }
      }
    }
    in.altitude = hw_.altimeter.latest();
    in.battery = hw_.battery.latest();
    in.battery_low = in.battery && in.battery->volts > 0 && in.battery->volts < p_.battery_low_v;
    in.link_up = link_up_;
    in.link_down_s = in.link_up ? 0 : (in.now_ns - link_down_since_ns_) * 1e-9;
    in.moving_platform = p_.moving_platform;
    in.kill = commands_.killed();
    in.motor_fault = hw_.motors.fault();
    const auto cmds = commands_.take();
    in.start = cmds.start;
    in.land = cmds.land;
    in.abort = cmds.abort;
    {
      std::lock_guard lock(mu_);
      in.target = target_;
      in.target_received_ns = target_received_ns_;
    }
    const auto out = core_.step(in, common::to_seconds(tick.dt));
    state_ = out.state;
    // Arm on the way into a spinning state; a refusal is a fault the mission sees next cycle.
    if (out.motors_on && !in.kill && (armed_ || (armed_ = hw_.motors.arm()))) {
      hw_.motors.command(out.motor_n);
    } else {
      hw_.motors.disarm();
      armed_ = false;
    }
    const auto stats = loop.stats();
    std::lock_guard lock(mu_);
    loop_stats_ = stats;
    battery_ = in.battery;
    setpoint_ = out.p_d;
    not_ready_ = out.not_ready;
    if (in.start && out.state == mission::State::kIdle) start_dropped_ = out.not_ready;
    if (!out.fault.empty()) {
      ++faults_;
      last_fault_ = out.fault;
    }
    if (out.transition) {
      if (ring_size_ == ring_.size()) {
        ++transitions_dropped_;  // the reporter is 64 behind: keep the newest
        ring_head_ = (ring_head_ + 1) % ring_.size();
        --ring_size_;
      }
      ring_[(ring_head_ + ring_size_) % ring_.size()] = {in.now_ns, *out.transition};
      ++ring_size_;
    }
  }
  control_done_ = true;
}

void FlightRunner::report_loop() {
  common::Nanos last_telemetry{0}, last_fault_report{0};
  uint64_t faults_reported = 0;
  while (true) {
    // Once the loop has ended, one more pass: its last transitions are reported too.
    const bool last = control_done_;
    if (!last) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::array<LoggedTransition, 64> batch;
    size_t n = 0;
    common::LoopStats stats;
    std::optional<hal::BatterySample> battery;
    {
      std::lock_guard lock(mu_);
      for (; n < ring_size_; ++n) batch[n] = ring_[(ring_head_ + n) % ring_.size()];
      ring_head_ = (ring_head_ + ring_size_) % ring_.size();
      ring_size_ = 0;
      stats = loop_stats_;
      battery = battery_;
      if (faults_ != faults_reported && hw_.clock.now() - last_fault_report >= std::chrono::seconds(1)) {
        spdlog::warn("flight core: {} unusable input(s) or command(s) since the last report; the last: {}",
                     faults_ - faults_reported, last_fault_);
        faults_reported = faults_;
        last_fault_report = hw_.clock.now();
      }
      // A start accepted a cycle before the drone stopped being ready to arm.
      if (!start_dropped_.empty()) {
        spdlog::warn("mission: the start command was not taken: {}", start_dropped_);
        start_dropped_ = {};
      }
    }
    for (size_t i = 0; i < n; ++i) {
      last_reason_ = std::string(batch[i].t.reason);
      spdlog::info("mission: {} ({})", mission::name(batch[i].t.to), batch[i].t.reason);
      if (transition_sink_) transition_sink_(batch[i].time_ns, batch[i].t);
      auto t = telemetry(stats, battery);
      t.mission_phase = static_cast<uint8_t>(batch[i].t.to);
      t.phase_name = std::string(mission::name(batch[i].t.to));
      link_.post(std::move(t));
    }
    const auto now = hw_.clock.now();
    if (now - last_telemetry >= common::from_seconds(p_.telemetry_period_s)) {
      last_telemetry = now;
      link_.post(telemetry(stats, battery));
    }
    if (last) break;
  }
}

void FlightRunner::camera_loop() {
  protocol::JpegEncoder encoder(p_.jpeg_quality);
  while (running_) {
    const auto img = hw_.camera.next_frame();
    if (!img) break;
    int64_t shown_ns = img->capture_time_ns;
    std::optional<hal::PoseSample> pose, target;
    if (p_.pose_at_stamp) {
      shown_ns -= common::from_seconds(p_.stamp_offset_s).count();
      std::lock_guard lock(poses_mu_);
      pose = poses_.at(shown_ns, kMaxPoseGapNs);
      target = target_poses_.at(shown_ns, kMaxPoseGapNs);
    } else {
      pose = hw_.pose.latest();
      if (hw_.target) target = hw_.target->latest();
    }
    link_.post(make_image_frame(shown_ns, img->frame_seq, img->width, img->height, img->gray, pose,
                                target, hw_.altimeter.latest(), p_.jpeg ? &encoder : nullptr));
    ++frames_sent_;
  }
}

}  // namespace alight::drone_app
