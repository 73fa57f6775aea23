// drone_app: the flight application. `--platform none` runs the link alone (a bench check of
// the network); `--platform sim` flies the whole landing in the simulated world against an
// ordinary ground station; `--platform ardrone2` flies the real drone
// on the lab's motion capture; `--platform companion` runs on a PX4 or ArduPilot vehicle's
// companion computer, which streams the camera and hands the answers to the autopilot.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "common/camera_config.hpp"
#include "common/cli.hpp"
#include "common/config.hpp"
#include "common/frame_check.hpp"
#include "common/logging.hpp"
#include "common/service_loop.hpp"
#include "common/shipped_files.hpp"
#include "drone_app/control/control_params.hpp"
#include "drone_app/drone_params.hpp"
#include "drone_app/flight_runner.hpp"
#include "drone_app/mission_params.hpp"
#include "drone_app/mocap_pose_source.hpp"
#include "drone_app/platform/ardrone2/ardrone2_params.hpp"
#include "drone_app/platform/ardrone2/gpio.hpp"
#include "drone_app/platform/companion/autopilot_pose_input.hpp"
#include "drone_app/platform/companion/companion_params.hpp"
#include "drone_app/platform/companion/companion_runner.hpp"
#include "drone_app/runner_params.hpp"
#include "protocol/auth.hpp"
#include "protocol/link/link_client.hpp"
#include "protocol/log/recorder.hpp"
#include "protocol/mavlink/mavlink_params.hpp"
#include "protocol/mavlink/mavlink_port.hpp"
#include "protocol/vrpn/mocap_params.hpp"
#ifdef ALIGHT_HAVE_SIM
#include <opencv2/core/utility.hpp>

#include "drone_app/platform/sim/sim_flight.hpp"
#include "sim/scenario.hpp"
#endif

namespace {

using namespace alight;
namespace asio = boost::asio;

struct SimArgs {
  std::string scenario = "paper_moving";
  bool lockstep = false;
  double speed = 1.0;
  std::string out_dir;
  int seed = -1;
  double answer_timeout_s = 2.0;
  std::string record_dir;
  int autopilot_port = 0;  // 0: drone_app's own flight core flies
  int render_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
};

protocol::Hello our_hello(const drone_app::DroneParams& drone) {
  protocol::Hello hello;
  hello.role = protocol::Role::kDrone;
  hello.drone_id = drone.id;
  hello.camera_model_id = drone.camera_model;
  hello.software = std::string("drone_app ") + ALIGHT_VERSION;
  return hello;
}

// The real drone's sections are checked whatever the platform, so a typo in them shows on the
// bench, not first on the drone.
void validate_hardware_sections(common::Config& cfg) {
  cfg.get(drone_app::runner_param_table());
  cfg.get(drone_app::ardrone2::ardrone2_param_table());
  cfg.get(drone_app::companion::companion_param_table());
  cfg.get(protocol::mavlink::mavlink_param_table());
}

// --record DIR: the drone's side of the flight recorder, started before the link so that the
// Hellos are in it. Returns false (after saying why) when the file cannot be made.
bool open_recorder(protocol::log::Recorder& rec, const std::string& dir, const common::Clock& clock,
                   const std::vector<std::pair<std::string, std::string>>& files,
                   const std::vector<std::string>& overrides) {
  if (dir.empty()) return true;
  const std::string program = std::string("drone_app ") + ALIGHT_VERSION;
  if (const auto why = rec.open(dir, program, protocol::log::config_snapshot(files, overrides), clock, "steady");
      !why.empty()) {
    spdlog::critical("cannot record: {}", why);
    return false;
  }
  spdlog::info("recording to {}", rec.writer().path());
  return true;
}

// Link only: no mission runs, so every command is refused with the reason.
int run_link_only(common::Config& cfg, const common::CommonOptions& opts) {
  const auto drone = cfg.get(drone_app::drone_param_table());
  const auto link_params = cfg.get(protocol::client_param_table());
  cfg.get(drone_app::mission_param_table());
  cfg.get(protocol::vrpn::mocap_param_table());
  validate_hardware_sections(cfg);
  cfg.check_all_used();

  common::SteadyClock clock;
  asio::io_context io;
  protocol::LinkClient* client_ptr = nullptr;
  protocol::LinkClient::Handlers h;
  h.on_message = [&](protocol::Message&& m) {
    if (const auto* cmd = std::get_if<protocol::Command>(&m)) {
      protocol::CommandAck ack;
      ack.command_id = cmd->command_id;
      ack.kind = cmd->kind;
      ack.accepted = false;
      ack.reason = "drone_app runs with --platform none: no mission to command";
      client_ptr->send(ack);
    }
  };
  protocol::LinkClient client(io, link_params, clock, our_hello(drone), h);
  client_ptr = &client;
  if (const auto key = protocol::auth::key_from_options(opts.key_file, opts.insecure, link_params.host)) client.set_key(*key);
  spdlog::info("drone '{}': connecting to the ground station at {}:{}", drone.id, link_params.host, link_params.port);
  client.start();
  common::run_until_signal(
      io, std::chrono::seconds(1),
      [&] {
        if (const auto conn = client.connection(); conn && client.connected()) {
          spdlog::info("status: link up, rtt {:.2f} ms, ground clock offset {:.3f} ms", conn->stats().last_rtt_ns / 1e6,
                       conn->stats().clock_offset_ns / 1e6);
        } else {
          spdlog::info("status: link down, retrying");
        }
      },
      [&] { client.stop(); });
  return 0;
}

// The AR.Drone 2: its devices, brought up in the order that makes each check meaningful (the
// IMU is calibrated before the motors may arm), then the runner until SIGINT or SIGTERM. Any
// device that does not come up stops the start with what it said; nothing spins.
int run_ardrone2(common::Config& cfg, const std::string& control_file, const common::CommonOptions& opts,
                 const std::string& record_dir) {
  namespace a2 = drone_app::ardrone2;
  const auto drone = cfg.get(drone_app::drone_param_table());
  const auto link_params = cfg.get(protocol::client_param_table());
  const auto mission = drone_app::to_config(cfg.get(drone_app::mission_param_table()));
  const auto mocap = cfg.get(protocol::vrpn::mocap_param_table());
  auto runner_params = cfg.get(drone_app::runner_param_table());
  const auto hw_flat = cfg.get(a2::ardrone2_param_table());
  cfg.check_all_used();
  auto control_cfg = common::Config::from_file(common::config_path(control_file));
  const auto control = drone_app::control::to_config(control_cfg.get(drone_app::control::control_param_table()));
  control_cfg.check_all_used();
  if (!mocap.enabled) {
    throw common::ConfigError(cfg.name(), "mocap.enabled", "true with --platform ardrone2: the drone flies on mocap");
  }
  const auto hw = a2::to_config(hw_flat, control.mixer.max_motor_n);
  runner_params.loop_rate_hz = control.loop_rate_hz;
  // The key before any device: a bad key file must not cost a calibration.
  const auto key = protocol::auth::key_from_options(opts.key_file, opts.insecure, link_params.host);

  common::SteadyClock clock;
  protocol::log::Recorder recorder;
  if (!open_recorder(recorder, record_dir, clock,
                     {{"config", opts.config_file}, {"control", common::config_path(control_file)}}, opts.overrides)) {
    return 1;
  }
  a2::DevGpio gpio;
  a2::Navboard nav(hw.navboard, clock, gpio);
  a2::MotorBoard motors(hw.motors, clock, gpio, nav.imu());
  drone_app::v4l2::V4l2Camera camera(hw.camera, clock);
  a2::Twl4030Battery battery(hw.battery, clock);
  const auto fail = [&](const std::string& why) {
    spdlog::critical("ardrone2: {}", why);
    nav.stop();
    battery.stop();
    return 1;
  };
  if (auto why = gpio.open(hw.gpio_device); !why.empty()) return fail("GPIO: " + why);
  if (auto why = nav.start(); !why.empty()) return fail(why);
  spdlog::info("ardrone2: calibrating the IMU: keep the drone still and level");
  if (auto why = nav.calibrate(); !why.empty()) return fail(why);
  if (auto why = motors.init(); !why.empty()) return fail(why);
  if (auto why = camera.open(); !why.empty()) return fail(why);
  if (auto why = battery.start(); !why.empty()) return fail(why);

  asio::io_context io;
  auto bodies = {*protocol::vrpn::parse_body_spec(mocap.drone_body), *protocol::vrpn::parse_body_spec(mocap.target_body)};
  protocol::vrpn::MocapClient mocap_client(io, protocol::vrpn::client_params(mocap, bodies), clock,
                                           recorder.pose_handler());
  drone_app::MocapPoseSource pose(mocap_client, 0), target(mocap_client, 1);
  drone_app::hal::Platform platform{clock, nav.imu(), motors, camera, pose, nav.altimeter(), battery, &target};
  drone_app::FlightCore core(control, mission.mission, mission.flight);
  drone_app::FlightRunner* runner_ptr = nullptr;
  protocol::LinkClient::Handlers h;
  h.on_connected = [&](const protocol::Hello&) { runner_ptr->on_link(true); };
  h.on_disconnected = [&](const std::string&) { runner_ptr->on_link(false); };
  if (recorder.is_open()) h.on_traffic = [&](bool sent, const protocol::Message& m) { recorder.message(0, sent, m); };
  h.on_message = [&](protocol::Message&& m) {
    if (const auto* t = std::get_if<protocol::TargetState>(&m)) {
      runner_ptr->on_target(*t);
    } else if (const auto* c = std::get_if<protocol::Command>(&m)) {
      runner_ptr->on_command(*c);
    }
  };
  protocol::LinkClient link(io, link_params, clock, our_hello(drone), h);
  if (key) link.set_key(*key);
  drone_app::FlightRunner runner(platform, core, link, runner_params);
  runner_ptr = &runner;
  mocap_client.start();
  link.start();
  runner.start();
  spdlog::info("ardrone2: flying on mocap from {}; ground station at {}:{}", mocap.server, link_params.host, link_params.port);
  common::run_until_signal(
      io, std::chrono::seconds(1),
      [&] {
        const auto s = runner.loop_stats();
        const auto b = battery.latest();
        if (const auto conn = link.connection(); conn && link.connected()) runner.on_link_rtt(conn->stats().last_rtt_ns);
        if (const auto lost = camera.status(); !lost.empty()) spdlog::warn("ardrone2: {}", lost);
        spdlog::info("status: {}, link {}, loop {:.1f} Hz (p99 jitter {:.0f} us, {} overruns), battery {}{}",
                     drone_app::mission::name(runner.state()), link.connected() ? "up" : "down", s.achieved_rate_hz,
                     s.jitter_p99_ns / 1e3, s.overruns, b ? fmt::format("{:.2f} V", b->volts) : std::string("unknown"),
                     motors.fault() ? ", MOTOR FAULT: " + motors.fault_reason() : std::string());
        recorder.flush();
      },
      [&] {
        camera.stop();
        runner.stop();
        link.stop();
        mocap_client.stop();
      });
  nav.stop();
  battery.stop();
  const auto ns = nav.stats();
  spdlog::info("navboard: {} frames, {} checksum errors, {} bytes skipped, {} read errors", ns.stream.frames,
               ns.stream.checksum_errors, ns.stream.bytes_skipped, ns.read_errors);
  return 0;
}

// A companion computer on a PX4 or ArduPilot vehicle: the camera streamed with the drone's
// pose (the autopilot's estimate, or the mocap), each answer handed to the autopilot as a
// LANDING_TARGET on the mavlink section's link. Nothing here flies: the autopilot lands.
int run_companion(common::Config& cfg, const common::CommonOptions& opts,
                  const std::string& record_dir) {
  namespace cp = drone_app::companion;
  namespace mav = protocol::mavlink;
  const auto drone = cfg.get(drone_app::drone_param_table());
  const auto link_params = cfg.get(protocol::client_param_table());
  const auto mocap = cfg.get(protocol::vrpn::mocap_param_table());
  const auto runner_params = cfg.get(drone_app::runner_param_table());
  const auto comp = cfg.get(cp::companion_param_table());
  const auto mavlink = cfg.get(mav::mavlink_param_table());
  // Read so that a file with the other platforms' sections is taken, and they are checked.
  cfg.get(drone_app::mission_param_table());
  cfg.get(drone_app::ardrone2::ardrone2_param_table());
  cfg.check_all_used();
  if (mavlink.output.empty()) {
    throw common::ConfigError(cfg.origin("mavlink"), "mavlink.output",
                              "the autopilot's link (udp://HOST:PORT or serial:///dev/DEVICE:BAUD) "
                              "with --platform companion: the answers go to it");
  }
  if (comp.pose == cp::PoseInput::kMocap && !mocap.enabled) {
    throw common::ConfigError(cfg.origin("mocap"), "mocap.enabled",
                              "true with companion.pose: mocap");
  }
  const auto link_cfg = mav::link_config(mavlink);
  const auto key = protocol::auth::key_from_options(opts.key_file, opts.insecure, link_params.host);

  common::SteadyClock clock;
  protocol::log::Recorder recorder;
  if (!open_recorder(recorder, record_dir, clock, {{"config", opts.config_file}}, opts.overrides))
    return 1;
  drone_app::v4l2::V4l2Camera camera(cp::camera_params(comp), clock);
  if (const auto why = camera.open(); !why.empty()) {
    spdlog::critical("companion: {}", why);
    return 1;
  }
  asio::io_context io;
  mav::MavlinkPort autopilot(io, link_cfg, clock);
  cp::CompanionRunner* runner_ptr = nullptr;
  // With the mocap too, the autopilot's poses are checked against it (on the io thread).
  common::FrameCheck frame_check;
  std::unique_ptr<protocol::vrpn::MocapClient> mocap_client;
  if (mocap.enabled) {
    auto bodies = {*protocol::vrpn::parse_body_spec(mocap.drone_body),
                   *protocol::vrpn::parse_body_spec(mocap.target_body)};
    auto record = recorder.pose_handler();
    mocap_client = std::make_unique<protocol::vrpn::MocapClient>(
        io, protocol::vrpn::client_params(mocap, bodies), clock,
        [&, record](const protocol::vrpn::BodyPose& p) {
          if (record) record(p);
          if (p.body == 1) {
            runner_ptr->on_target_pose(drone_app::to_pose_sample(p));
            return;
          }
          frame_check.mocap(p.receive_time_ns, p.p_world, p.q_world_body);
          if (comp.pose == cp::PoseInput::kMocap) runner_ptr->on_pose(drone_app::to_pose_sample(p));
        });
  }
  protocol::LinkClient::Handlers h;
  if (recorder.is_open())
    h.on_traffic = [&](bool sent, const protocol::Message& m) { recorder.message(0, sent, m); };
  h.on_message = [&](protocol::Message&& m) {
    if (const auto* t = std::get_if<protocol::TargetState>(&m)) {
      runner_ptr->on_answer(*t);
    } else if (const auto* c = std::get_if<protocol::Command>(&m)) {
      runner_ptr->on_command(*c);
    }
  };
  protocol::LinkClient link(io, link_params, clock, our_hello(drone), h);
  if (key) link.set_key(*key);
  cp::CompanionParams params;
  params.jpeg = runner_params.jpeg;
  params.jpeg_quality = runner_params.jpeg_quality;
  params.pose_at_stamp = runner_params.pose_at_stamp;
  params.stamp_offset_s = runner_params.stamp_offset_s;
  params.t_body_cam = Eigen::Vector3d(comp.camera_position_m[0], comp.camera_position_m[1],
                                      comp.camera_position_m[2]);
  cp::CompanionRunner runner(camera, link, autopilot, params);
  runner_ptr = &runner;
  // The autopilot's poses: the images' (companion.pose: autopilot; then its streams are asked
  // for where they do not come), and what the mocap is checked against where both come.
  mav::AutopilotPoseConfig pc;
  pc.autopilot_component_id = static_cast<uint8_t>(mavlink.autopilot_component_id);
  pc.world_yaw_deg = mavlink.world_yaw_deg;
  const bool pose_from_autopilot = comp.pose == cp::PoseInput::kAutopilot;
  cp::AutopilotPoseInput pose_input(
      io, autopilot, clock, pc, static_cast<uint8_t>(mavlink.system_id),
      [&](const drone_app::hal::PoseSample& s) {
        frame_check.autopilot(s.time_ns, s.p_world_body, s.q_world_body);
        if (pose_from_autopilot) runner_ptr->on_pose(s);
      },
      pose_from_autopilot);
  if (const auto ec = autopilot.start(*mav::parse_output(mavlink.output))) {
    spdlog::critical("companion: cannot open the autopilot's link {}: {}", mavlink.output,
                     ec.message());
    return 1;
  }
  spdlog::info("companion: {}", mav::describe(mavlink));
  spdlog::info(
      "companion: camera {} {}x{} at {:.1f} fps; the drone's pose from {}; ground station at {}:{}",
      comp.camera_device, comp.camera_width, comp.camera_height, camera.fps(),
      comp.pose == cp::PoseInput::kAutopilot ? "the autopilot's estimate" : "mocap " + mocap.server,
      link_params.host, link_params.port);
  runner.start();
  link.start();
  pose_input.start();
  if (mocap_client) mocap_client->start();
  common::run_until_signal(
      io, std::chrono::seconds(1),
      [&] {
        const auto s = runner.stats();
        const auto last = runner.last_pose_ns();
        const double pose_age_s = last ? common::to_seconds(clock.now() - common::Nanos(last)) : -1;
        if (const auto lost = camera.status(); !lost.empty()) spdlog::warn("companion: {}", lost);
        const auto frames = frame_check.agreement();
        spdlog::info(
            "status: link {}, {} images sent ({} without a pose, {} dropped by the camera), {} "
            "answers; {}; pose {}{}",
            link.connected() ? "up" : "down", s.frames_sent, s.frames_without_pose,
            camera.dropped(), s.answers, autopilot.status(),
            pose_age_s < 0 ? std::string("never received")
                           : fmt::format("{:.2f} s old", pose_age_s),
            mocap_client ? "; the autopilot's frame and the mocap's " + frames.text()
                         : std::string());
        // The mistake that sends a PX4 vehicle to the wrong place: said every second it lasts.
        if (frames.known && !frames.agree) {
          spdlog::warn(
              "companion: the autopilot's local frame is not the mocap's ({}): PX4 flies to a "
              "LANDING_TARGET's position in its own frame, so it would land that far off. Feed "
              "the mocap to its estimator in the world's axes and origin, or set "
              "mavlink.world_yaw_deg",
              frames.text());
        }
        if (pose_from_autopilot && (pose_age_s < 0 || pose_age_s > 0.5)) {
          const auto& ap = pose_input.pose();
          const std::string asked =
              !ap.refusal().empty() ? "it refused to stream them when asked (" + ap.refusal() + ")"
              : ap.stats().stream_requests
                  ? fmt::format("asked {} times to stream them", ap.stats().stream_requests / 2)
                  : std::string("it will be asked to stream them");
          spdlog::warn(
              "companion: no recent pose from the autopilot: it must stream "
              "LOCAL_POSITION_NED with ATTITUDE_QUATERNION, or ODOMETRY, to this link "
              "(docs/px4-ardupilot.md); {}",
              asked);
        }
        protocol::Telemetry t;
        t.time_ns = clock.now().count();
        t.phase_name = "companion";
        t.last_transition = "the autopilot flies and lands";
        if (const auto conn = link.connection(); conn && link.connected())
          t.link_rtt_ms = static_cast<float>(conn->stats().last_rtt_ns / 1e6);
        link.post(std::move(t));
        recorder.flush();
      },
      [&] {
        camera.stop();
        runner.stop();
        link.stop();
        pose_input.stop();
        autopilot.stop();
        if (mocap_client) mocap_client->stop();
      });
  return 0;
}

#ifdef ALIGHT_HAVE_SIM
std::string scenario_path(const std::string& name_or_file) {
  if (name_or_file.find('/') != std::string::npos || name_or_file.ends_with(".yaml")) return name_or_file;
  return common::config_path("scenarios/" + name_or_file + ".yaml");
}

void print_summary(const drone_app::sim_platform::Summary& s, const std::string& scenario) {
  std::printf("\n  scenario            %s\n", scenario.c_str());
  std::printf("  result              %s\n", s.landed ? "LANDED" : "NOT LANDED");
  std::printf("  why                 %s\n", s.outcome.c_str());
  if (s.touchdown_error_m >= 0) {
    std::printf("  touchdown error     %.3f m (%.3f forward, %.3f right of the plate centre), %.2f m/s down\n",
                s.touchdown_error_m, s.touchdown_offset.x(), s.touchdown_offset.y(), s.touchdown_speed_mps);
  }
  if (s.time_to_land_s >= 0) std::printf("  time to land        %.1f s\n", s.time_to_land_s);
  std::printf(
      "  prediction error    ours: predicted - truth at the time predicted, while flown on it\n"
      "                      x mean %+.3f rms %.3f m, y mean %+.3f rms %.3f m (%d samples)\n",
      s.prediction_mean_m.x(), s.prediction_rms_m.x(), s.prediction_mean_m.y(),
      s.prediction_rms_m.y(), s.prediction_samples);
  std::printf(
      "                      the paper's: truth - prediction at the same time, from the first "
      "detection\n"
      "                      x mean %+.3f rms %.3f m, y mean %+.3f rms %.3f m (%d samples)\n",
      s.paper_error_mean_m.x(), s.paper_error_rms_m.x(), s.paper_error_mean_m.y(),
      s.paper_error_rms_m.y(), s.paper_samples);
  std::printf("  vision error        x mean %+.3f rms %.3f m, y mean %+.3f rms %.3f m\n", s.vision_mean_m.x(),
              s.vision_rms_m.x(), s.vision_mean_m.y(), s.vision_rms_m.y());
  std::printf("  detection rate      %.1f %% over the landing\n", 100 * s.detection_rate);
  std::printf("  frames              %d sent, %d answered, %d unanswered\n", s.frames_sent, s.answers, s.answers_lost);
  std::printf("  reply latency       p50 %.2f ms, p99 %.2f ms (wall)\n", s.latency_p50_ms, s.latency_p99_ms);
  if (const auto& l = s.control_loop) {
    std::printf(
        "  control loop        %.1f Hz, jitter p50 %.0f us, p99 %.0f us, max %.0f us (simulated "
        "time), %llu overruns\n",
        l->achieved_rate_hz, l->jitter_p50_ns / 1e3, l->jitter_p99_ns / 1e3, l->jitter_max_ns / 1e3,
        static_cast<unsigned long long>(l->overruns));
  }
  std::printf("  time                %.1f s simulated in %.1f s (%.1fx real time)\n\n", s.sim_time_s, s.wall_time_s,
              s.wall_time_s > 0 ? s.sim_time_s / s.wall_time_s : 0);
}

int run_sim(common::Config& cfg, const SimArgs& args, const std::string& control_file,
            const std::vector<std::string>& scenario_overrides, const common::CommonOptions& opts) {
  namespace sp = drone_app::sim_platform;
  // The camera draws its rows on OpenCV's threads: in lockstep the ground station waits for
  // each frame, so its core is free while the frame is drawn. A campaign flying one run per
  // core asks for one.
  cv::setNumThreads(args.render_threads);
  const auto drone = cfg.get(drone_app::drone_param_table());
  const auto link_params = cfg.get(protocol::client_param_table());
  const auto mission = drone_app::to_config(cfg.get(drone_app::mission_param_table()));
  const auto mocap = cfg.get(protocol::vrpn::mocap_param_table());
  validate_hardware_sections(cfg);
  cfg.check_all_used();
  auto control_cfg = common::Config::from_file(common::config_path(control_file));
  const auto control = drone_app::control::to_config(control_cfg.get(drone_app::control::control_param_table()));
  control_cfg.check_all_used();
  auto sc_cfg = common::Config::from_file(scenario_path(args.scenario));
  sc_cfg.add_overrides(scenario_overrides);
  auto scenario = sim::load_scenario(sc_cfg);
  sc_cfg.check_all_used();
  if (args.seed >= 0) scenario.seed = static_cast<uint32_t>(args.seed);
  scenario = sim::with_seed_variation(scenario);
  const auto camera = common::load_camera_model(common::config_path(scenario.camera_files.calibration));
  const auto layout = common::load_marker_layout(common::config_path(scenario.camera_files.layout));
  sim::World world(scenario, camera, layout, common::extrinsics(scenario.camera_files));

  drone_app::FlightCore core(control, mission.mission, mission.flight);
  sp::SimClock sim_clock;
  common::SteadyClock wall;
  protocol::log::Recorder recorder;
  if (!open_recorder(recorder, args.record_dir, wall,
                     {{"config", opts.config_file},
                      {"control", common::config_path(control_file)},
                      {"scenario", scenario_path(args.scenario)}},
                     opts.overrides)) {
    return 1;
  }
  asio::io_context io;
  std::atomic<bool> stop{false};
  asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& ec, int) {
    if (!ec) stop = true;
  });

  protocol::vrpn::MocapServerParams server_params;
  protocol::vrpn::parse_server(mocap.server, server_params.bind_address, server_params.port);
  server_params.trackers = {"drone", "ugv"};
  protocol::vrpn::MocapServer mocap_server(io, server_params);
  if (const auto ec = mocap_server.start()) {
    spdlog::critical("sim: cannot serve mocap on {}: {}", mocap.server, ec.message());
    return 1;
  }
  std::unique_ptr<protocol::vrpn::MocapClient> mocap_client;
  if (!args.lockstep) {
    auto bodies = {*protocol::vrpn::parse_body_spec(mocap.drone_body), *protocol::vrpn::parse_body_spec(mocap.target_body)};
    mocap_client = std::make_unique<protocol::vrpn::MocapClient>(io, protocol::vrpn::client_params(mocap, bodies),
                                                                 sim_clock, recorder.pose_handler());
  }

  sp::SimFlight* flight_ptr = nullptr;
  protocol::LinkClient::Handlers h;
  h.on_message = [&](protocol::Message&& m) {
    if (const auto* t = std::get_if<protocol::TargetState>(&m)) {
      flight_ptr->on_target(*t);
    } else if (const auto* c = std::get_if<protocol::Command>(&m)) {
      flight_ptr->on_command(*c);
    }
  };
  if (recorder.is_open()) h.on_traffic = [&](bool sent, const protocol::Message& m) { recorder.message(0, sent, m); };
  protocol::LinkClient link(io, link_params, wall, our_hello(drone), h);
  if (const auto key = protocol::auth::key_from_options(opts.key_file, opts.insecure, link_params.host)) link.set_key(*key);
  std::unique_ptr<sp::AutopilotUdp> autopilot;
  if (args.autopilot_port) {
    autopilot = std::make_unique<sp::AutopilotUdp>(io, wall);
    if (const auto ec = autopilot->start(static_cast<uint16_t>(args.autopilot_port))) {
      spdlog::critical("sim: cannot serve the autopilot's MAVLink on 127.0.0.1:{}: {}",
                       args.autopilot_port, ec.message());
      return 1;
    }
  }
  sp::SimOptions opt;
  opt.lockstep = args.lockstep;
  opt.autopilot = autopilot != nullptr;
  opt.jpeg_quality = scenario.camera.jpeg_quality;
  opt.speed = args.speed;
  opt.answer_timeout_s = args.answer_timeout_s;
  const auto runner = cfg.get(drone_app::runner_param_table());
  opt.pose_at_stamp = runner.pose_at_stamp;
  opt.stamp_offset_s = runner.stamp_offset_s;
  opt.target_marker_offset_m = runner.target_marker_offset_m;
  opt.target_marker_yaw_deg = runner.target_marker_yaw_deg;
  sp::SimFlight flight(
      scenario, world, core, control,
      sp::SimLinks{link, mocap_server, mocap_client.get(),
                   *protocol::vrpn::axis_preset(mocap.frame, mocap.scale), recorder.pose_handler(),
                   args.lockstep ? &io : nullptr, autopilot.get()},
      sim_clock, opt);
  flight_ptr = &flight;
  link.start();
  if (mocap_client) mocap_client->start();
  // Lockstep, the world's thread runs io itself (SimLinks::io), kept from running out of work
  // between its turns; paced, the network has a thread of its own.
  auto io_work = asio::make_work_guard(io);
  std::thread io_thread;
  if (!args.lockstep) io_thread = std::thread([&] { io.run(); });
  spdlog::info("sim: scenario '{}' (seed {}), {} mode{}, mocap served on {}, ground station at {}:{}", scenario.name,
               scenario.seed, args.lockstep ? "lockstep" : "paced",
               args.lockstep ? "" : fmt::format(" at {}x", args.speed), mocap.server, link_params.host, link_params.port);
  const auto summary = flight.run(stop);
  if (autopilot) {
    const auto& m = autopilot->mavlink();
    spdlog::info(
        "sim: the autopilot took {} LANDING_TARGETs and refused {} (not a position in "
        "MAV_FRAME_LOCAL_NED); {} bytes were not MAVLink",
        m.taken(), m.refused(), m.parser_stats().garbage_bytes + m.parser_stats().bad_crc);
  }
  asio::post(io, [&] {
    signals.cancel();
    link.stop();
    if (mocap_client) mocap_client->stop();
    mocap_server.stop();
    if (autopilot) autopilot->stop();
  });
  io_work.reset();
  if (io_thread.joinable()) {
    io_thread.join();
  } else {
    io.run();
  }

  print_summary(summary, scenario.name);
  if (!args.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(args.out_dir, ec);
    std::string error;
    if (ec || !flight.report().write(args.out_dir, summary, error)) {
      spdlog::critical("sim: {}", ec ? "cannot create " + args.out_dir + ": " + ec.message() : error);
      return 1;
    }
    spdlog::info("sim: flight written to {}", args.out_dir);
  }
  return summary.landed ? common::kExitOk : common::kExitNotLanded;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"alight drone_app: the flight application"};
  app.set_version_flag("--version", ALIGHT_VERSION);
  common::CommonOptions opts;
  common::add_common_options(app, opts, common::config_dir() + "/drone_app.yaml");
  std::string platform = "none";
  std::vector<std::string> platforms{"none", "ardrone2", "companion"};
#ifdef ALIGHT_HAVE_SIM
  platforms.push_back("sim");
#endif
  app.add_option(
         "--platform", platform,
         "hardware to fly: none (link only), ardrone2 (the drone itself), companion (a PX4 or "
         "ArduPilot vehicle's companion computer; its default --config is "
         "config/drone_companion.yaml), sim (the simulated world)")
      ->check(CLI::IsMember(platforms))
      ->capture_default_str();
  std::string control_file = "drone_ardrone2.yaml";
  app.add_option("--control", control_file,
                 "control configuration (gains, limits, airframe; a relative path: from the "
                 "working directory, else config/)")
      ->capture_default_str();
  SimArgs sim;
  app.add_option("--scenario", sim.scenario, "sim: a scenario name (config/scenarios/NAME.yaml) or file")
      ->capture_default_str();
  auto* lockstep = app.add_flag("--lockstep", sim.lockstep,
                                "sim: wait for each frame's answer (deterministic for a seed)");
  app.add_option("--speed", sim.speed, "sim, paced: simulated seconds per wall second")
      ->check(CLI::Range(0.05, 20.0))
      ->capture_default_str();
  app.add_option("--seed", sim.seed, "sim: the scenario's random seed, replaced")->check(CLI::Range(0, 2147483647));
  app.add_option("--out", sim.out_dir, "sim: directory for flight.csv, answers.csv, timing.csv, events.csv and summary.json");
  app.add_option("--answer-timeout", sim.answer_timeout_s, "sim, lockstep: seconds to wait for one answer")
      ->check(CLI::Range(0.05, 60.0))
      ->capture_default_str();
  app.add_option("--autopilot-port", sim.autopilot_port,
                 "sim, lockstep: fly as a PX4 vehicle's precision landing does, on the "
                 "LANDING_TARGETs that the station's --mavlink sends to 127.0.0.1:PORT, not on "
                 "drone_app's own flight core")
      ->check(CLI::Range(1, 65535))
      ->needs(lockstep);
  app.add_option("--render-threads", sim.render_threads,
                 "sim: threads drawing the camera's images (default: one a core)")
      ->check(CLI::Range(1, 64));
  app.add_option("--record", sim.record_dir,
                 "record every message sent and received, and the mocap, to DIR/drone_app-<time>.alog");
  bool help_params = false;
  app.add_flag("--help-params", help_params, "list every configuration key with its default, unit and range");
  if (const auto code = common::parse_command_line(app, argc, argv)) return *code;
  if (platform == "companion" && app.get_option("--config")->count() == 0)
    opts.config_file = common::config_dir() + "/drone_companion.yaml";

  try {
    common::setup_logging("drone", opts.log_level, opts.log_file);
    if (help_params) {
      std::printf("%s%s%s%s%s", drone_app::drone_param_table().describe().c_str(),
                  protocol::client_param_table().describe().c_str(), drone_app::mission_param_table().describe().c_str(),
                  protocol::vrpn::mocap_param_table().describe().c_str(),
                  drone_app::control::control_param_table().describe().c_str());
      std::printf("%s%s%s%s", drone_app::runner_param_table().describe().c_str(),
                  drone_app::ardrone2::ardrone2_param_table().describe().c_str(),
                  drone_app::companion::companion_param_table().describe().c_str(),
                  protocol::mavlink::mavlink_param_table().describe().c_str());
#ifdef ALIGHT_HAVE_SIM
      std::printf("%s", sim::describe_scenario_params().c_str());
#endif
      return 0;
    }
    auto cfg = common::Config::from_file(opts.config_file);
#ifdef ALIGHT_HAVE_SIM
    if (platform == "sim") {
      // --set for a scenario section goes to the scenario file, the rest to drone_app's.
      std::vector<std::string> ours, scenario_overrides;
      for (const auto& o : opts.overrides) {
        const auto section = o.substr(0, o.find('.'));
        const auto& names = sim::scenario_sections();
        (std::find(names.begin(), names.end(), section) != names.end() ? scenario_overrides : ours).push_back(o);
      }
      cfg.add_overrides(ours);
      return run_sim(cfg, sim, control_file, scenario_overrides, opts);
    }
#endif
    cfg.add_overrides(opts.overrides);
    if (platform == "ardrone2") return run_ardrone2(cfg, control_file, opts, sim.record_dir);
    if (platform == "companion") return run_companion(cfg, opts, sim.record_dir);
    return run_link_only(cfg, opts);
  } catch (const common::ConfigError& e) {
    spdlog::critical("configuration error: {}", e.what());
    return common::kExitUsage;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return common::kExitFailure;
  }
}
