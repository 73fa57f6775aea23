#include "drone_app/platform/sim/sim_flight.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <thread>
#include <utility>

#include "common/quaternion.hpp"
#include "drone_app/image_frame_builder.hpp"

namespace alight::drone_app::sim_platform {

namespace vrpn = protocol::vrpn;
using mission::State;

SimClock::SimClock() { anchor(at(0), 1.0); }

common::Nanos SimClock::by_wall(common::Nanos wall) const {
  return sim_anchor_ + common::Nanos(static_cast<int64_t>(
                           static_cast<double>((wall - wall_anchor_).count()) * speed_));
}

common::Nanos SimClock::now() const {
  const auto w = wall_.now();
  std::lock_guard l(mu_);
  const auto t = by_wall(w);
  return bounded_ ? std::min(t, world_) : t;
}

common::Nanos SimClock::paced() const {
  const auto w = wall_.now();
  std::lock_guard l(mu_);
  return by_wall(w);
}

void SimClock::sleep_until(common::Nanos deadline) {
  std::unique_lock l(mu_);
  while (true) {
    if (bounded_ && world_ < deadline) {
      cv_.wait(l);
      continue;
    }
    // Within a microsecond: the wall's nanoseconds times a speed round.
    if (by_wall(wall_.now()) + std::chrono::microseconds(1) >= deadline) return;
    const auto wall_deadline =
        wall_anchor_ + common::Nanos(static_cast<int64_t>(std::ceil(
                           static_cast<double>((deadline - sim_anchor_).count()) / speed_)));
    cv_.wait_until(
        l, std::chrono::steady_clock::time_point(
               std::chrono::duration_cast<std::chrono::steady_clock::duration>(wall_deadline)));
  }
}

void SimClock::anchor(common::Nanos sim, double speed) {
  const auto w = wall_.now();
  {
    std::lock_guard l(mu_);
    wall_anchor_ = w;
    sim_anchor_ = sim;
    speed_ = speed;
  }
  cv_.notify_all();
}

void SimClock::world_at(common::Nanos t) {
  {
    std::lock_guard l(mu_);
    world_ = t;
    bounded_ = true;
  }
  cv_.notify_all();
}

void SimClock::release() {
  {
    std::lock_guard l(mu_);
    bounded_ = false;
  }
  cv_.notify_all();
}

SimFlight::SimFlight(const sim::Scenario& scenario, sim::World& world, FlightCore& core,
                     const control::ControlConfig& control, SimLinks links, SimClock& clock,
                     SimOptions options)
    : sc_(scenario),
      world_(world),
      core_(core),
      control_(control),
      links_(links),
      clock_(clock),
      opt_(options),
      in_process_({{"drone", 0}, {"ugv", 0}}, links.mocap_axes, 0.05, scenario.mocap_latency_s,
                  SimClock::kEpochS, scenario.mocap_latency_jitter_s, scenario.seed * 7919u + 9),
      encoder_(options.jpeg_quality),
      to_mocap_(links.mocap_axes.inverse()),
      link_delay_(scenario.link_latency_s, scenario.link_latency_p99_s),
      link_rng_(scenario.seed * 7919u + 8),
      mocap_delay_(scenario.mocap_latency_s, scenario.mocap_latency_jitter_s,
                   scenario.seed * 7919u + 12),
      marker_(target_marker_offset(opt_.target_marker_offset_m, opt_.target_marker_yaw_deg)) {
  report_.set_scenario(sc_.name, sc_.seed);
  if (opt_.autopilot) {
    if (!opt_.lockstep || !links_.autopilot || !links_.io)
      throw std::invalid_argument(
          "SimFlight: the autopilot mode is lockstep's, with the autopilot's port");
    autopilot_.emplace(control_, opt_.precland);
  }
  if (opt_.lockstep) {
    if (links_.on_pose) in_process_.on_pose(links_.on_pose);
    return;
  }
  if (!links_.mocap_client)
    throw std::invalid_argument("SimFlight: a paced run needs the drone's own mocap client");
  drone_pose_.emplace(*links_.mocap_client, 0);
  target_pose_.emplace(*links_.mocap_client, 1);
  devices_.emplace(hal::Platform{clock_, imu_, motors_, camera_, *drone_pose_, altimeter_, battery_,
                                 &*target_pose_});
  RunnerParams rp;
  rp.loop_rate_hz = control_.loop_rate_hz;
  rp.jpeg = opt_.jpeg;
  rp.jpeg_quality = opt_.jpeg_quality;
  rp.battery_low_v = opt_.battery_low_v;
  rp.moving_platform = sc_.moving_platform;
  rp.pose_at_stamp = opt_.pose_at_stamp;
  rp.stamp_offset_s = opt_.stamp_offset_s;
  rp.target_marker_offset_m = opt_.target_marker_offset_m;
  rp.target_marker_yaw_deg = opt_.target_marker_yaw_deg;
  runner_ = std::make_unique<FlightRunner>(*devices_, core_, links_.link, rp);
  runner_->on_transition([this](int64_t time_ns, const mission::Transition& t) {
    std::lock_guard l(mu_);
    runner_events_.push_back(
        {SimClock::seconds(common::Nanos(time_ns)), t.to, std::string(t.reason)});
  });
}

void SimFlight::take_runner_events() {
  std::vector<Event> events;
  {
    std::lock_guard l(mu_);
    events.swap(runner_events_);
  }
  for (auto& e : events) report_.add_event(std::move(e));
}

void SimFlight::on_target(const protocol::TargetState& t) {
  const double now_s = SimClock::seconds(clock_.now());
  const auto wall = wall_.now();
  {
    std::lock_guard l(mu_);
    double rtt = 0;
    mission::State state = state_;
    Fate fate;
    if (const auto it = sent_.find(t.frame_seq); it != sent_.end()) {
      rtt = common::to_seconds(wall - it->second.wall) * 1e3;
      state = it->second.state;
      fate = it->second.fate;
      sent_.erase(it);
    }
    arrived_[t.frame_seq] = Answer{t, rtt, now_s, state, fate};
  }
  cv_.notify_all();
}

void SimFlight::on_command(const protocol::Command& c) {
  if (runner_) {
    runner_->on_command(c);
  } else {
    links_.link.send(commands_.accept(c));
  }
}

std::optional<hal::PoseSample> SimFlight::pose_now(double now_s) {
  in_process_.deliver(now_s);
  const auto& p = in_process_.latest(0);
  if (!p) return std::nullopt;
  return to_pose_sample(*p);
}

std::optional<TargetMocap> SimFlight::target_mocap() const {
  const auto& p = in_process_.latest(1);
  if (!p) return std::nullopt;
  return to_target_mocap(to_pose_sample(*p), marker_);
}

protocol::ImageFrame SimFlight::frame_of(const sim::CameraShot& shot, int64_t stamp_ns,
                                         const std::optional<hal::PoseSample>& pose,
                                         const std::optional<hal::PoseSample>& target,
                                         std::optional<double> sonar) {
  std::optional<hal::AltitudeSample> altitude;
  if (sonar) altitude = hal::AltitudeSample{stamp_ns, *sonar};
  return make_image_frame(stamp_ns, shot.seq, shot.image.cols, shot.image.rows,
                          std::span<const uint8_t>(shot.image.data, shot.image.total()), pose,
                          target, altitude, opt_.jpeg ? &encoder_ : nullptr);
}

void SimFlight::remember_sent(uint32_t seq, Fate fate) {
  std::lock_guard l(mu_);
  sent_[seq] = Sent{wall_.now(), state_, fate};
  // Frames whose answers never came are forgotten after a while.
  while (sent_.size() > 256) sent_.erase(sent_.begin());
}

void SimFlight::send_frame(protocol::ImageFrame f, Fate fate) {
  remember_sent(f.frame_seq, fate);
  links_.link.post(std::move(f));
  ++frames_sent_;
}

bool SimFlight::wait_answer(uint32_t seq) {
  const auto timeout = std::chrono::duration<double>(opt_.answer_timeout_s);
  if (!links_.io) {
    std::unique_lock l(mu_);
    return cv_.wait_for(l, timeout, [&] {
      return arrived_.count(seq) > 0 || !links_.link.connected();
    }) && arrived_.count(seq) > 0;
  }
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(timeout);
  while (true) {
    {
      std::lock_guard l(mu_);
      if (arrived_.count(seq) > 0) return true;
    }
    if (!links_.link.connected() || std::chrono::steady_clock::now() >= deadline) return false;
    links_.io->run_one_until(deadline);
  }
}

void SimFlight::poll_io() {
  if (links_.io) links_.io->poll();
}

void SimFlight::run_io_for(common::Nanos wall) {
  if (links_.io) {
    links_.io->run_for(wall);
  } else {
    std::this_thread::sleep_for(wall);
  }
}

void SimFlight::await_answers(double due_by_s, bool link_up) {
  while (!awaited_.empty() && awaited_.front().due_s <= due_by_s + 1e-9) {
    const uint32_t seq = awaited_.front().seq;
    awaited_.pop_front();
    if (!link_up || answered_.count(seq)) continue;
    if (!wait_answer(seq)) {
      ++answers_lost_;
      spdlog::warn("sim: no answer to frame {} within {:.1f} s", seq, opt_.answer_timeout_s);
    }
  }
}

void SimFlight::take_answers(double now_s) {
  // The answers that came, in order, and which of them were lost on the way (lockstep).
  std::vector<std::pair<Due, bool>> came;
  {
    std::lock_guard l(mu_);
    for (auto& [seq, a] : arrived_) {
      answered_.insert(seq);
      Due d;
      d.row.seq = seq;
      d.row.t_capture = SimClock::seconds(common::Nanos(a.t.capture_time_ns));
      d.row.state = a.state_at_capture;
      d.row.wall_round_trip_ms = a.wall_rtt_ms;
      d.row.answer = a.t;
      d.due_s = opt_.lockstep    ? a.fate.due_s
                : paced_delays() ? std::max(a.arrived_s, a.fate.due_s)
                                 : a.arrived_s;
      came.emplace_back(std::move(d), (opt_.lockstep || paced_delays()) && a.fate.lost);
    }
    arrived_.clear();
  }
  for (auto& [d, lost] : came) {
    // The station sends the LANDING_TARGET right after the answer, so they come in the same
    // order; one lost on the way takes its LANDING_TARGET with it.
    if (autopilot_ && d.row.answer.detected && d.row.answer.filter_valid)
      d.landing_target = landing_target_of_answer();
    if (lost) {
      ++answers_lost_;
      continue;
    }
    pending_.push_back(std::move(d));
  }
  while (answered_.size() > 256) answered_.erase(answered_.begin());
  while (!pending_.empty() && pending_.front().due_s <= now_s + 1e-9) {
    auto& d = pending_.front();
    d.row.t_applied = now_s;
    target_ = d.row.answer;
    target_received_ns_ = SimClock::at(now_s).count();
    if (d.landing_target) landing_target_ = d.landing_target;
    if (runner_) runner_->on_target(d.row.answer);
    report_.add_answer(d.row);
    pending_.pop_front();
  }
}

std::optional<Eigen::Vector3d> SimFlight::landing_target_of_answer() {
  auto& queue = links_.autopilot->mavlink().targets();
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(opt_.answer_timeout_s));
  // Once one has not come, none is waited for again: a station that sends none would
  // otherwise hold every answer for the whole timeout.
  if (landing_targets_missing_ == 0) {
    while (queue.empty() && std::chrono::steady_clock::now() < deadline)
      links_.io->run_one_until(deadline);
  } else {
    links_.io->poll();
  }
  if (queue.empty()) {
    if (landing_targets_missing_++ == 0) {
      spdlog::warn(
          "sim: an answer that saw the marker came without its LANDING_TARGET (is the station's "
          "--mavlink pointed at the autopilot's port?)");
    }
    return std::nullopt;
  }
  const auto p = queue.front();
  queue.pop_front();
  if (!p && !std::exchange(landing_target_refused_told_, true)) {
    spdlog::warn(
        "sim: the autopilot refused a LANDING_TARGET: it takes PX4's form only, a position in "
        "MAV_FRAME_LOCAL_NED (the station's mavlink.flavour px4)");
  }
  return p;
}

void SimFlight::pace(double t_s, bool link_up) {
  if (opt_.lockstep && link_up) return;
  const auto world_now = SimClock::at(t_s);
  // The world has got this far: the other threads' clock may go on to here (paced).
  if (runner_) clock_.world_at(world_now);
  // A world slower than its pace (a slow machine, a sanitizer build) falls behind the wall.
  // Past 100 ms behind, the wall's time is set back to the world's, so that the run goes
  // slower than asked (its real-time factor says so) instead of racing to catch up later; the
  // clock the other threads read never went past the world, so it does not jump.
  if (clock_.paced() - world_now > std::chrono::milliseconds(100)) {
    clock_.anchor(world_now, opt_.lockstep ? 1.0 : opt_.speed);
    if (!std::exchange(behind_told_, true)) {
      spdlog::warn(
          "sim: the world runs behind its pace at t = {:.2f} s; the clock follows it (slower than "
          "asked)",
          t_s);
    }
  }
  if (links_.io) {
    // Lockstep without a link: the io_context runs while the wall catches up, so that the
    // link can come back.
    for (auto ahead = world_now - clock_.paced(); ahead > common::Nanos(0);
         ahead = world_now - clock_.paced()) {
      links_.io->run_one_for(ahead);
    }
    return;
  }
  clock_.sleep_until(world_now);
}

Summary SimFlight::run(const std::atomic<bool>& stop) {
  const double dt = 1.0 / opt_.physics_hz;
  const int control_every = std::max(1, static_cast<int>(std::lround(opt_.physics_hz / control_.loop_rate_hz)));
  const double control_dt = control_every * dt;
  const int log_every = std::max(1, static_cast<int>(std::lround(opt_.log_period_s / control_dt)));
  const auto wall_start = wall_.now();
  std::array<double, 4> cmd{};
  bool started = false;
  double landed_at = -1;
  std::string outcome;
  bool landed = false;
  uint64_t step = 0, control_ticks = 0;
  std::string last_reason = "start-up";
  double last_telemetry_s = 0;
  double last_fault_log_s = -1e9;
  std::optional<hal::AltitudeSample> last_echo;
  bool mocap_lost_told = false, sonar_dead_told = false;
  if (opt_.lockstep) {
    // Time starts with the ground station there, so that a run does not depend on how long
    // it took to connect.
    const auto give_up = wall_.now() + common::from_seconds(opt_.connect_timeout_s);
    while (!links_.link.connected() && !stop && wall_.now() < give_up)
      run_io_for(std::chrono::milliseconds(5));
    if (!links_.link.connected()) {
      report_.set_frames(0, 0);
      return report_.summarise(stop ? "stopped by a signal" : "no ground station to fly with",
                               false, 0, 0, common::to_seconds(wall_.now() - wall_start));
    }
    // And with its mocap client there: the world runs many times faster than the client's
    // reconnect delay, so a flight that started without it would give the station (and its
    // recording) no mocap for the first simulated seconds, more of them the faster the machine.
    const auto mocap_give_up = wall_.now() + common::from_seconds(opt_.mocap_connect_timeout_s);
    while (links_.mocap_server.ready_clients() == 0 && !stop && wall_.now() < mocap_give_up) {
      run_io_for(std::chrono::milliseconds(2));
    }
    if (links_.mocap_server.ready_clients() == 0) {
      spdlog::warn("sim: no mocap client within {:.0f} s; flying without one (the ground station sees no mocap)",
                   opt_.mocap_connect_timeout_s);
    }
  }
  bool link_up = links_.link.connected();
  const auto flight_start = wall_.now();
  clock_.anchor(SimClock::at(0), opt_.lockstep ? 1.0 : opt_.speed);
  if (runner_) {
    clock_.world_at(SimClock::at(0));
    runner_->on_link(link_up);
    runner_->start();
  }
  while (true) {
    if (runner_) cmd = motors_.thrust();
    const auto ws = world_.step(cmd, dt);
    ++step;
    const double t = world_.time();
    if (world_.drone_mocap_lost() && !std::exchange(mocap_lost_told, true)) {
      spdlog::warn("sim: the drone's mocap body is lost from t = {:.2f} s (scenario)", t);
    }
    if (world_.sonar_dead() && !std::exchange(sonar_dead_told, true)) {
      spdlog::warn("sim: the sonar is dead from t = {:.2f} s (scenario)", t);
    }
    const auto& d = world_.drone().state();
    const auto& v = world_.vehicle().state();
    if (ws.contact.touched_down) {
      const Eigen::Vector2d rel = d.p.head<2>() - v.xy;
      const double c = std::cos(v.psi), s = std::sin(v.psi);
      report_.on_touchdown(t, ws.contact.on_platform, Eigen::Vector2d(c * rel.x() + s * rel.y(), -s * rel.x() + c * rel.y()),
                           ws.contact.velocity.z());
    }
    const double plate_h = world_.vehicle().params().plate_height_m;
    auto serve = [&](const char* body, const vrpn::FeedSample& smp) {
      links_.mocap_server.publish(body, 0, to_mocap_.position(smp.p), to_mocap_.attitude(smp.q),
                                  std::nullopt, SimClock::at(smp.time_s).count() * 1e-9);
    };
    auto publish = [&](const char* body, size_t idx, const std::optional<vrpn::FeedSample>& smp) {
      if (!smp) return;
      if (opt_.lockstep) in_process_.push(idx, *smp);
      // Paced, the scenario's mocap latency can hold a sample back before the server sends it.
      if (paced_delays()) {
        held_mocap_.push_back({mocap_delay_.due(t), body, *smp});
        return;
      }
      serve(body, *smp);
    };
    publish("drone", 0, ws.drone_mocap);
    publish("ugv", 1, ws.ugv_mocap);
    // Sent now, as a thread of its own would send them.
    if (ws.drone_mocap || ws.ugv_mocap) poll_io();
    if (opt_.lockstep && opt_.pose_at_stamp) {
      if (const auto pose = pose_now(t)) poses_.add(*pose);
      if (const auto& target = in_process_.latest(1)) target_poses_.add(to_pose_sample(*target));
    }
    while (!held_mocap_.empty() && held_mocap_.front().due_s <= t + 1e-9) {
      serve(held_mocap_.front().body, held_mocap_.front().sample);
      held_mocap_.pop_front();
    }

    if (step % control_every == 0) {
      ++control_ticks;
      poll_io();
      const bool now_up = links_.link.connected();
      if (now_up != link_up && opt_.lockstep) {
        // Lockstep waits for answers only while there is someone to answer; without, wall pace.
        if (!now_up) clock_.anchor(SimClock::at(t), 1.0);
        spdlog::info("sim: link {} at t = {:.2f} s: {}", now_up ? "up" : "down", t,
                     now_up ? "waiting for each answer again" : "running at wall pace until it is back");
      }
      if (!now_up && link_up) link_down_since_s_ = t;
      if (runner_ && now_up != link_up) runner_->on_link(now_up);
      link_up = now_up;
      await_answers(t, link_up);
      take_answers(t);
      const int64_t now_ns = SimClock::at(t).count();
      hal::ImuSample imu;
      imu.time_ns = now_ns;
      world_.imu(control_dt, imu.gyro, imu.accel);
      // A dead sonar leaves its last echo, stamped when it came, as the navboard's does.
      if (const auto echo = world_.sonar()) last_echo = hal::AltitudeSample{now_ns, *echo};
      const double volts = opt_.battery_full_v - (opt_.battery_full_v - opt_.battery_empty_v) * std::min(1.0, t / opt_.battery_life_s);
      const hal::BatterySample battery{
          now_ns, volts,
          (volts - opt_.battery_empty_v) / (opt_.battery_full_v - opt_.battery_empty_v)};
      world_.set_battery_charge(battery.fraction);
      State state;
      Eigen::Vector3d p_d;
      bool motors_on;
      if (runner_) {
        // The drone's own runtime takes these on its own threads, as on the drone.
        imu_.put(imu);
        if (last_echo) altimeter_.put(*last_echo);
        battery_.put(battery);
        take_runner_events();
        // The operator presses start until the drone takes it, as one would at a refusal.
        if (!started && t >= sc_.start_after_s && runner_->state() == State::kIdle &&
            drone_pose_->latest() && link_up && runner_->start_mission().accepted) {
          started = true;
          report_.set_start(t);
        }
        state = runner_->state();
        p_d = runner_->setpoint();
        motors_on = motors_.armed();
        std::lock_guard l(mu_);
        state_ = state;
      } else if (autopilot_) {
        PreclandInputs pin;
        pin.t_s = t;
        if (const auto pose = pose_now(t)) {
          pin.p = pose->p_world_body;
          if (pose->velocity_valid) pin.v = pose->v_world_body;
          pin.q = pose->q_world_body;
        }
        pin.omega = imu.gyro;
        pin.target = std::exchange(landing_target_, std::nullopt);
        // The lab's script keeps the land waypoint on the platform, on its mocap.
        if (const auto platform = target_mocap()) pin.land_xy = platform->pose.head<2>();
        if (!started && t >= sc_.start_after_s && pin.p && link_up) {
          pin.start = true;
          started = true;
          report_.set_start(t);
        }
        const auto out = autopilot_->step(pin);
        state = report_state(out.state);
        p_d = out.p_sp;
        motors_on = out.motors_on;
        cmd = out.motors_on ? out.motor_n : std::array<double, 4>{};
        if (out.transition) {
          spdlog::info("autopilot: {} ({}) at t = {:.2f} s", name(out.state), *out.transition, t);
          report_.add_event(
              {t, state, std::string(name(out.state)) + ": " + std::string(*out.transition)});
        }
        std::lock_guard l(mu_);
        state_ = state;
      } else {
        FlightInputs in;
        in.now_ns = now_ns;
        in.imu = imu;
        in.pose = pose_now(t);
        in.target_mocap = target_mocap();
        in.altitude = last_echo;
        in.battery = battery;
        in.battery_low = volts < opt_.battery_low_v;
        in.link_up = link_up;
        in.link_down_s = link_up ? 0 : t - link_down_since_s_;
        in.moving_platform = sc_.moving_platform;
        in.kill = commands_.killed();
        in.target = target_;
        in.target_received_ns = target_received_ns_;
        const auto cmds = commands_.take();
        in.start = cmds.start;
        in.land = cmds.land;
        in.abort = cmds.abort;
        if (!started && t >= sc_.start_after_s && state_ == State::kIdle && in.pose && link_up) {
          in.start = true;
          started = true;
          report_.set_start(t);
        }
        const auto out = core_.step(in, control_dt);
        {
          std::lock_guard l(mu_);
          state_ = out.state;
        }
        state = out.state;
        p_d = out.p_d;
        motors_on = out.motors_on;
        cmd = out.motors_on && !in.kill ? out.motor_n : std::array<double, 4>{};
        if (!out.fault.empty() && t - last_fault_log_s >= 1.0) {
          last_fault_log_s = t;
          spdlog::warn("flight core at t = {:.2f} s: {}", t, out.fault);
        }
        if (out.transition) {
          spdlog::info("mission: {} ({}) at t = {:.2f} s", mission::name(out.transition->to),
                       out.transition->reason, t);
          report_.add_event({t, out.transition->to, std::string(out.transition->reason)});
          last_reason = std::string(out.transition->reason);
        }
        // On every transition and once a simulated second, as the real runner does, so that a
        // console always has the phase and the battery.
        if (out.transition || t - last_telemetry_s >= 1.0) {
          last_telemetry_s = t;
          protocol::Telemetry tel;
          tel.time_ns = now_ns;
          tel.mission_phase = static_cast<uint8_t>(out.state);
          tel.phase_name = std::string(mission::name(out.state));
          tel.last_transition = last_reason;
          // This loop keeps its rate exactly: it waits for nothing but the simulation.
          tel.loop_rate_hz = static_cast<float>(1.0 / control_dt);
          tel.battery_v = static_cast<float>(volts);
          tel.battery_fraction = static_cast<float>(battery.fraction);
          links_.link.post(tel);
        }
      }
      if (control_ticks % log_every == 0) {
        FlightRow r;
        r.t = t;
        r.p_drone = d.p;
        r.yaw_drone = common::yaw_of(d.q);
        r.target << v.plate_centre(plate_h), v.psi;
        r.target_v = v.velocity().head<2>();
        r.p_d = p_d;
        r.state = state;
        r.motors_on = motors_on;
        r.detected = target_ && target_->detected;
        report_.add_row(r);
      }
      if (state == State::kLanded && landed_at < 0) landed_at = t;
      if (landed_at >= 0 && t - landed_at >= 1.0) {
        // A second after the motors stopped, so the report sees the drone settled.
        landed = true;
        outcome = "landed";
        break;
      }
      if (state == State::kKill) {
        outcome = "killed by the operator";
        break;
      }
      if (t >= sc_.duration_s) {
        outcome = "not landed after " + std::to_string(static_cast<int>(sc_.duration_s)) +
                  " s (in " + std::string(mission::name(state)) + ")";
        break;
      }
      if (stop) {
        outcome = "stopped by a signal";
        break;
      }
      if ((d.q * Eigen::Vector3d::UnitZ()).z() < std::cos(1.2)) {
        outcome = "crashed: tilted past 70 degrees";
        break;
      }
    }
    if (world_.camera_due()) {
      const auto shot = world_.capture();
      // Drawn only where the scenario asks for a scatter or a loss, so that the others' runs
      // stay as they were.
      auto fate_of = [&] {
        Fate fate;
        fate.due_s = shot.mid_exposure_s + link_delay_.draw(link_rng_);
        fate.lost = sc_.answer_loss > 0 && uniform_(link_rng_) < sc_.answer_loss;
        return fate;
      };
      if (runner_) {
        // To the drone's camera thread, which pairs it with its pose and sonar, encodes it
        // and sends it.
        remember_sent(shot.seq, fate_of());
        camera_.put(hal::CameraImage{
            SimClock::at(shot.capture_time_s).count(), shot.seq, shot.image.cols, shot.image.rows,
            std::vector<uint8_t>(shot.image.data, shot.image.data + shot.image.total())});
      } else if (link_up) {
        // With no ground station there is no one to send to: the frame is taken and dropped
        // (and no sonar echo is drawn for it, which would take a draw of the world's noise).
        // The station has one frame at a time (a second would take the first one's place, as
        // the newest frame does on a real link), so the last one's answer comes before this
        // one leaves; it was drawn and encoded while the station worked.
        int64_t stamp_ns = SimClock::at(shot.capture_time_s).count();
        std::optional<hal::PoseSample> pose, target;
        if (opt_.pose_at_stamp) {
          stamp_ns -= common::from_seconds(opt_.stamp_offset_s).count();
          pose = poses_.at(stamp_ns, kMaxPoseGapNs);
          target = target_poses_.at(stamp_ns, kMaxPoseGapNs);
        } else {
          pose = pose_now(t);
          if (const auto& latest = in_process_.latest(1)) target = to_pose_sample(*latest);
        }
        auto frame = frame_of(shot, stamp_ns, pose, target, world_.sonar());
        const Fate fate = fate_of();
        await_answers(std::numeric_limits<double>::infinity(), link_up);
        awaited_.push_back({shot.seq, fate.due_s});
        send_frame(std::move(frame), fate);
        // Onto the socket before the world goes on, so that the station works while it does.
        poll_io();
      }
    }
    pace(t, link_up);
  }
  // The last frame's answer too, so that the station has answered every frame it was sent
  // before the link closes.
  if (opt_.lockstep) await_answers(std::numeric_limits<double>::infinity(), links_.link.connected());
  cmd = {};
  if (runner_) {
    clock_.release();
    camera_.close();
    runner_->stop();
    take_runner_events();
    frames_sent_ = static_cast<int>(runner_->frames_sent());
  }
  report_.set_frames(frames_sent_, answers_lost_);
  report_.finish();
  // Landed on the floor (a landing in place, or a miss) is a landing, but not the one asked for.
  if (landed && !world_.drone().resting()) landed = false;
  auto s = report_.summarise(outcome, landed, world_.time(),
                             common::to_seconds(wall_.now() - flight_start),
                             common::to_seconds(flight_start - wall_start));
  if (runner_) s.control_loop = runner_->loop_stats();
  s.rig = Summary::Rig{world_.T_mocap_body_cam(), world_.T_platform_body_target(),
                       sc_.stamp_offset_s, sc_.mocap_latency_s, world_.camera_model()};
  if (landed && !s.landed) {
    s.outcome = "landed off the platform";
    // The transition before Landed says why (a landing in place, and its reason).
    const auto& ev = report_.events();
    for (auto it = ev.rbegin(); it != ev.rend(); ++it) {
      if (it->to != State::kLanded) {
        s.outcome += " (" + std::string(mission::name(it->to)) + ": " + it->reason + ")";
        break;
      }
    }
  }
  return s;
}

}  // namespace alight::drone_app::sim_platform
