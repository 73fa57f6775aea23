// ground_station: the TCP server drones connect to; answers each camera frame with a target
// state.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <random>

#include "common/cli.hpp"
#include "common/config.hpp"
#include "common/frame_check.hpp"
#include "common/histogram.hpp"
#include "common/log_limiter.hpp"
#include "common/logging.hpp"
#include "common/printable.hpp"
#include "common/service_loop.hpp"
#include "common/shipped_files.hpp"
#include "ground_station/command_client.hpp"
#include "ground_station/drone_sessions.hpp"
#include "ground_station/estimation/target_filter.hpp"
#include "ground_station/filter_tuning.hpp"
#include "ground_station/frame_annotator.hpp"
#include "ground_station/frame_handler.hpp"
#include "ground_station/ground_setup.hpp"
#include "ground_station/log_commands.hpp"
#include "ground_station/log_images.hpp"
#include "ground_station/log_mcap.hpp"
#include "ground_station/mocap_command.hpp"
#include "ground_station/operator_console.hpp"
#include "ground_station/process_memory.hpp"
#include "ground_station/rig_commands.hpp"
#include "ground_station/session_pipeline.hpp"
#include "ground_station/terminal.hpp"
#include "ground_station/video_sink.hpp"
#include "ground_station/vision/marker_sheet.hpp"
#include "ground_station/vision/target_measurement.hpp"
#include "ground_station/vision_commands.hpp"
#include "protocol/auth.hpp"
#include "protocol/link/link_server.hpp"
#include "protocol/log/recorder.hpp"
#include "protocol/mavlink/autopilot_pose.hpp"
#include "protocol/mavlink/mavlink_port.hpp"
#include "protocol/vrpn/mocap_client.hpp"
#include "protocol/vrpn/mocap_params.hpp"

namespace {

using namespace alight;
namespace asio = boost::asio;

// Per-second figures of the answers, kept on the network thread.
struct AnswerStats {
  uint64_t answers = 0, detected = 0, outer = 0, inner = 0, joint = 0;
  common::DurationHistogram total, decode, detect, pose, filter;
  double last_sigma_xy = 0;
  void add(const protocol::TargetState& a) {
    ++answers;
    detected += a.detected;
    outer += a.marker_used == protocol::MarkerUsed::kOuter;
    inner += a.marker_used == protocol::MarkerUsed::kInner;
    joint += a.marker_used == protocol::MarkerUsed::kJoint;
    total.add(a.total_ns);
    decode.add(a.decode_ns);
    detect.add(a.detect_ns);
    pose.add(a.pose_ns);
    filter.add(a.filter_ns);
    if (a.filter_valid)
      last_sigma_xy = std::sqrt(std::max(a.covariance_diag[0], a.covariance_diag[1]));
  }
};

struct ServeOptions {
  std::string kf_file = "kf_paper_moving.yaml";
  std::string video;   // annotated camera view: an .mp4 or .avi, one a drone
  bool view = false;   // the same, live in a window
  std::string record;  // flight recorder directory
  bool no_console = false;  // no keys or status area even in a terminal
  std::string port_file;    // where to write the link's port once it listens
  std::string mavlink;      // mavlink.output's value, from --mavlink
};

// The port, written whole or not at all (a reader polling for the file never sees half of it).
bool write_port_file(const std::string& path, uint16_t port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << port << "\n";
    if (!f.flush()) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

int serve(const common::CommonOptions& opts, const ServeOptions& serve_opts) {
  const std::string& kf_file = serve_opts.kf_file;
  auto overrides = opts.overrides;
  if (!serve_opts.mavlink.empty()) overrides.push_back("mavlink.output=" + serve_opts.mavlink);
  const auto setup = ground_station::load_ground_setup(opts.config_file, kf_file, overrides);
  const auto& link_params = setup.link;
  const auto& mocap = setup.mocap;
  const auto& camera = setup.camera;
  const auto& layout = setup.layout;
  const auto& extrinsics = setup.extrinsics;
  const auto& filter_params = setup.filter;
  spdlog::info("camera {}x{} f={:.1f} px, {} marker(s), filter {} (N = {})", camera.width,
               camera.height, camera.fx, layout.markers.size(), kf_file, filter_params.N);

  common::SteadyClock clock;
  protocol::log::Recorder recorder;
  if (!serve_opts.record.empty()) {
    const std::string program = std::string("ground_station ") + ALIGHT_VERSION;
    if (const auto why = recorder.open(serve_opts.record, program, setup.snapshot, clock, "steady"); !why.empty()) {
      spdlog::critical("cannot record: {}", why);
      return 1;
    }
    spdlog::info("recording to {}", recorder.writer().path());
  }
  asio::io_context io;
  // Ground truth of the drone and of the platform, for the status line now and for the
  // estimator's error figures and the convergence phase later.
  std::unique_ptr<protocol::vrpn::MocapClient> truth;
  if (mocap.enabled) {
    truth = std::make_unique<protocol::vrpn::MocapClient>(
        io,
        protocol::vrpn::client_params(mocap, {*protocol::vrpn::parse_body_spec(mocap.drone_body),
                                              *protocol::vrpn::parse_body_spec(mocap.target_body)}),
        clock, recorder.pose_handler());
    truth->start();
  }
  // Each answer as a LANDING_TARGET to an autopilot, where asked.
  namespace mav = protocol::mavlink;
  std::unique_ptr<mav::MavlinkPort> mavlink;
  // Where the autopilot streams its pose to the station too, it is checked against the images'
  // (the mocap's): a local frame that is not the mocap's sends PX4 to the wrong place. A radio
  // link may carry a position a second: a window of 10 s.
  mav::AutopilotPose autopilot_pose(
      {static_cast<uint8_t>(setup.mavlink.autopilot_component_id), setup.mavlink.world_yaw_deg});
  common::FrameCheck frame_check({.window_s = 10, .min_pairs = 10});
  if (!setup.mavlink.output.empty()) {
    mavlink = std::make_unique<mav::MavlinkPort>(io, mav::link_config(setup.mavlink), clock);
    mavlink->listen([&](const mav::Frame& f, const mav::Message& m, int64_t now_ns) {
      const bool used = autopilot_pose.on_frame(f, m, now_ns, mavlink->link().autopilot_clock());
      for (const auto& s : autopilot_pose.take())
        frame_check.autopilot(s.time_ns, s.p_world_body, s.q_world_body);
      return used;
    });
    if (const auto ec = mavlink->start(*protocol::mavlink::parse_output(setup.mavlink.output))) {
      spdlog::critical("cannot send MAVLink to {}: {}", setup.mavlink.output, ec.message());
      return 1;
    }
    spdlog::info("{}", mav::describe(setup.mavlink));
  }
  const auto mavlink_status = [&]() -> std::string {
    if (!mavlink) return "";
    if (!autopilot_pose.stats().poses) return ", " + mavlink->status();
    return ", " + mavlink->status() + ", its frame and the mocap's " +
           frame_check.agreement().text();
  };
  const auto warn_frames = [&] {
    if (const auto a = frame_check.agreement(); a.known && !a.agree) {
      spdlog::warn(
          "MAVLink: the autopilot's local frame is not the mocap's ({}): PX4 flies to a "
          "LANDING_TARGET's position in its own frame, so it would land that far off. Feed the "
          "mocap to its estimator in the world's axes and origin, or set mavlink.world_yaw_deg",
          a.text());
    }
  };
  auto mocap_status = [&]() -> std::string {
    if (!truth) return "mocap off";
    if (!truth->connected()) return "mocap " + mocap.server + " not connected";
    const int64_t now = clock.now().count();
    return std::string("mocap drone ") + (truth->stale(0, now) ? "STALE" : "ok") + ", target " +
           (truth->stale(1, now) ? "STALE" : "ok");
  };

  // The annotated view of each drone's frames, drawn on the pipelines' worker threads.
  std::unique_ptr<ground_station::VideoSinks> videos;
  if (!serve_opts.video.empty() || serve_opts.view) {
    videos = std::make_unique<ground_station::VideoSinks>(serve_opts.video, serve_opts.view);
  }
  const auto observer_for = [&](const std::string& drone_id) {
    ground_station::SessionPipeline::FrameObserver observer;
    if (!videos) return observer;
    observer = [&, drone_id](const protocol::ImageFrame& f,
                             const ground_station::FrameHandler& handler,
                             const protocol::TargetState& a) {
      if (handler.last_gray().size() != static_cast<size_t>(camera.width) * camera.height) return;
      const cv::Mat gray(camera.height, camera.width, CV_8UC1, const_cast<uint8_t*>(handler.last_gray().data()));
      videos->add(
          drone_id,
          ground_station::annotate_frame(gray, handler.last_detections(), a, f, camera, extrinsics),
          f.capture_time_ns);
    };
    return observer;
  };

  // Drones and `ground_station command` consoles, and where commands and answers go. Command
  // ids start at random each run: an answer for a command cannot be guessed.
  std::random_device entropy;
  ground_station::DroneSessions sessions(entropy());
  // The operator's own console: keys in this terminal, and the drones' status lines.
  ground_station::OperatorConsole::Params console_params;
  console_params.first_command_id = entropy();
  ground_station::OperatorConsole console(console_params);
  const auto& drones = sessions.drones();
  common::LogLimiter stray_log;
  std::map<protocol::SessionId, uint64_t> images_this_second;
  std::map<protocol::SessionId, std::unique_ptr<ground_station::SessionPipeline>> pipelines;
  AnswerStats second;
  uint64_t frames_total = 0, answered_total = 0, dropped_total = 0;

  protocol::Hello hello;
  hello.role = protocol::Role::kGroundStation;
  hello.software = std::string("ground_station ") + ALIGHT_VERSION;

  protocol::LinkServer* server_ptr = nullptr;
  protocol::LinkServer::Handlers h;
  if (recorder.is_open()) {
    h.on_traffic = [&](protocol::SessionId id, bool sent, const protocol::Message& m) {
      recorder.message(static_cast<uint32_t>(id), sent, m);
    };
  }
  h.on_connected = [&](protocol::SessionId id, const protocol::Hello& peer) {
    const std::string drone_id = common::printable(peer.drone_id);
    if (peer.role == protocol::Role::kConsole) {
      sessions.console_ready(id);
      spdlog::info("console connected (session {}, {})", id, common::printable(peer.software));
      if (recorder.is_open()) recorder.event("session " + std::to_string(id) + " connected: console");
      return;
    }
    if (peer.role != protocol::Role::kDrone) {
      server_ptr->close(id, "a peer in the ground station's role is not a drone");
      return;
    }
    if (recorder.is_open()) recorder.event("session " + std::to_string(id) + " connected: drone '" + drone_id + "'");
    if (const auto older = sessions.drone_ready(id, peer.drone_id)) {
      spdlog::warn("drone '{}' connected again (session {}): its session {} is replaced", drone_id, id, *older);
      server_ptr->close(*older, "replaced by a newer session of the same drone");
    }
    console.drone_connected(id, sessions.name(id));
    spdlog::info("drone '{}' (session {}, camera '{}', {}) connected", drone_id, id,
                 common::printable(peer.camera_model_id), common::printable(peer.software));
    auto handler = std::make_unique<ground_station::FrameHandler>(clock, camera, layout, extrinsics,
                                                                  filter_params);
    pipelines[id] = std::make_unique<ground_station::SessionPipeline>(
        std::move(handler), clock,
        [&, id](protocol::TargetState&& a, const protocol::ImageFrame& f) {
          std::optional<mav::DronePose> pose;
          if (f.pose_valid) pose = mav::DronePose{f.p_world_body, f.q_world_body};
          asio::post(io, [&, id, a = std::move(a), pose] {
            second.add(a);
            ++answered_total;
            server_ptr->send(id, a);
            if (!mavlink) return;
            // The image's capture on the station's clock, through the link's clock offset;
            // before it has one, now (never later than the image).
            const auto conn = server_ptr->session(id);
            const int64_t capture_ns = conn && conn->clock_sync().valid()
                                           ? conn->clock_sync().to_local_time(a.capture_time_ns)
                                           : clock.now().count();
            mavlink->send_answer(a, pose, extrinsics.t_body_cam, capture_ns);
            if (pose) frame_check.mocap(capture_ns, pose->p_world_body, pose->q_world_body);
          });
        },
        observer_for(peer.drone_id));
  };
  h.on_message = [&](protocol::SessionId id, protocol::Message&& m) {
    if (auto* frame = std::get_if<protocol::ImageFrame>(&m)) {
      ++frames_total;
      ++images_this_second[id];
      const auto it = pipelines.find(id);
      if (it != pipelines.end()) it->second->submit(std::move(*frame));
    } else if (const auto* t = std::get_if<protocol::Telemetry>(&m); t && sessions.is_drone(id)) {
      spdlog::debug("drone {}: phase {} ({})", common::printable(sessions.name(id)), common::printable(t->phase_name),
                    common::printable(t->last_transition));
      console.telemetry(id, *t, clock.now().count());
    } else if (const auto* ack = std::get_if<protocol::CommandAck>(&m); ack && sessions.is_drone(id)) {
      const auto now = clock.now().count();
      const uint64_t strays = console.stray_acks();
      if (console.acknowledged(id, *ack, now)) {
        if (console.stray_acks() == strays) {
          spdlog::info("console: {}", console.feedback());
        } else if (stray_log.allow(now)) {
          spdlog::warn("session {}: dropped an answer to the console's command {}, which was sent to another session ({} more "
                       "not logged)", id, ack->command_id, stray_log.take_suppressed());
        }
      } else if (const auto f = sessions.acknowledged(id, *ack)) {
        spdlog::info("drone {}: command {} {}: {}", common::printable(sessions.name(id)), ack->command_id,
                     ack->accepted ? "accepted" : "refused", common::printable(ack->reason));
        server_ptr->send(f->to, f->ack);
      } else if (stray_log.allow(now)) {
        spdlog::warn("session {}: dropped an answer to command {}, which was not sent there ({} more not logged)", id,
                     ack->command_id, stray_log.take_suppressed());
      }
    } else if (const auto* cmd = std::get_if<protocol::Command>(&m); cmd && sessions.is_console(id)) {
      // On the network thread, ahead of any frame still in a pipeline: a kill waits for nothing.
      const auto routed = sessions.route(id, *cmd);
      if (const auto* refused = std::get_if<protocol::CommandAck>(&routed)) {
        server_ptr->send(id, *refused);
        return;
      }
      const auto& send = std::get<ground_station::DroneSessions::Send>(routed);
      spdlog::info("console {}: command {} to drone {} (as {})", id, cmd->command_id, common::printable(sessions.name(send.to)),
                   send.command.command_id);
      server_ptr->send(send.to, send.command);
    }
  };
  h.on_disconnected = [&](protocol::SessionId id, const std::string& reason) {
    const bool was_drone = sessions.is_drone(id);
    for (const auto& f : sessions.lost(id)) server_ptr->send(f.to, f.ack);
    if (!was_drone) return;
    console.drone_lost(id, reason);
    images_this_second.erase(id);
    if (recorder.is_open()) recorder.event("session " + std::to_string(id) + " lost: " + reason);
    spdlog::warn("drone session {} lost: {}", id, reason);
    if (const auto it = pipelines.find(id); it != pipelines.end()) {
      dropped_total += it->second->dropped();
      if (const auto s = it->second->stats().stamp_offset) {
        spdlog::info(
            "drone session {}: the poses sent with its images were {:+.1f} ms (+- {:.1f}) from the "
            "instants the images show (the online estimate, over {} images)",
            id, s->offset_s * 1e3, s->sigma_s * 1e3, s->samples);
      }
    }
    pipelines.erase(id);
  };

  protocol::LinkServer server(io, link_params, clock, hello, h);
  server_ptr = &server;
  if (const auto key = protocol::auth::key_from_options(opts.key_file, opts.insecure, link_params.bind_address)) server.set_key(*key);
  if (const auto ec = server.start()) {
    spdlog::critical("cannot listen on {}:{}: {}", link_params.bind_address, link_params.port,
                     ec.message());
    return 1;
  }
  if (!serve_opts.port_file.empty() && !write_port_file(serve_opts.port_file, server.port())) {
    spdlog::critical("cannot write the link's port to {}", serve_opts.port_file);
    return 1;
  }

  // The console's edges: keys from this terminal when it is one, the status area below the
  // log, and a 100 ms tick that resends unacknowledged kills and refreshes the link figures.
  std::unique_ptr<ground_station::KeyTerminal> keys;
  std::shared_ptr<ground_station::StatusArea> area;
  if (!serve_opts.no_console && ::isatty(STDERR_FILENO)) keys = ground_station::KeyTerminal::open(STDIN_FILENO);
  std::string station_line = "waiting for drones";
  const auto send_console = [&](const ground_station::OperatorConsole::Send& s) {
    if (recorder.is_open()) {
      recorder.event(std::string("console: ") + ground_station::command_word(s.command.kind) + " to drone " + s.command.drone_id);
    }
    server.send(s.session, s.command);
  };
  const auto redraw = [&] {
    if (!area) return;
    auto lines = console.drone_lines(clock.now().count());
    lines.insert(lines.begin(), station_line);
    lines.push_back(console.legend());
    area->set_lines(std::move(lines));
  };
  asio::posix::stream_descriptor key_input(io);
  std::array<char, 16> key_bytes{};
  std::function<void()> read_keys = [&] {
    key_input.async_read_some(asio::buffer(key_bytes), [&](const boost::system::error_code& ec, size_t n) {
      if (ec) return;  // stdin closed: the keys are gone, the server goes on
      for (size_t i = 0; i < n; ++i) {
        if (key_bytes[i] == '\033') break;  // an arrow or function key's sequence: not ours
        const auto r = console.key(key_bytes[i], clock.now().count());
        if (r.send) {
          spdlog::info("console: {} to drone {} (command {})", ground_station::command_word(r.send->command.kind),
                       r.send->command.drone_id, r.send->command.command_id);
          send_console(*r.send);
        }
        if (r.quit) {
          spdlog::info("console: quit");
          std::raise(SIGINT);  // the same way out as Ctrl-C
        }
      }
      redraw();
      read_keys();
    });
  };
  if (keys) {
    area = ground_station::install_status_area(stderr, "status: ");
    key_input.assign(::dup(keys->fd()));
    read_keys();
    spdlog::info("console: keys act on the connected drone (the legend below); --no-console for a plain log");
  }
  asio::steady_timer console_timer(io);
  std::function<void()> console_tick = [&] {
    console_timer.expires_after(std::chrono::milliseconds(100));
    console_timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec) return;
      for (const auto& s : console.tick(clock.now().count())) send_console(s);
      redraw();
      console_tick();
    });
  };
  console_tick();

  common::run_until_signal(
      io, std::chrono::seconds(1),
      [&] {
        for (const auto& [id, name] : drones) {
          const auto conn = server.session(id);
          if (!conn) continue;
          const auto& st = conn->stats();
          console.link(id, {static_cast<double>(images_this_second[id]), st.last_rtt_ns / 1e6,
                            st.messages_rejected + st.auth_unsigned + st.auth_bad_signature + st.auth_replayed,
                            conn->signed_link()});
          images_this_second[id] = 0;
        }
        uint64_t dropped = 0;
        // Each drone's images against their poses, where the online fit has settled.
        std::string stamps;
        for (const auto& [id, p] : pipelines) {
          dropped += p->dropped();
          if (const auto s = p->stats().stamp_offset) {
            const auto name = drones.find(id);
            stamps += fmt::format(
                ", poses {:+.1f} +- {:.1f} ms from their images{}", s->offset_s * 1e3,
                s->sigma_s * 1e3,
                drones.size() > 1 && name != drones.end() ? " (" + name->second + ")" : "");
          }
        }
        const auto& a = second;
        const char* marker = a.detected == 0
                                 ? "none"
                                 : (a.joint ? "joint" : (a.inner >= a.outer ? "inner" : "outer"));
        station_line =
            fmt::format(
                "status: {} drone(s), {} frames/s, detected {:.0f}%, marker {}, "
                "latency p50 {:.2f} ms p99 {:.2f} ms "
                "(decode {:.2f}, detect {:.2f}, pose {:.2f}, filter {:.3f} ms p50), {} dropped, "
                "filter sigma_xy {:.3f} m, {}{}",
                drones.size(), a.answers, a.answers ? 100.0 * a.detected / a.answers : 0.0, marker,
                a.total.quantile(0.5) / 1e6, a.total.quantile(0.99) / 1e6,
                a.decode.quantile(0.5) / 1e6, a.detect.quantile(0.5) / 1e6,
                a.pose.quantile(0.5) / 1e6, a.filter.quantile(0.5) / 1e6, dropped, a.last_sigma_xy,
                mocap_status(), stamps) +
            mavlink_status();
        // Logged in any case: a terminal's status area leaves these lines to the log file.
        spdlog::info("{}", station_line);
        warn_frames();
        for (const auto& line : console.drone_lines(clock.now().count())) spdlog::info("status: drone {}", line);
        second = AnswerStats{};
        recorder.flush();
      },
      [&] {
        console_timer.cancel();
        key_input.close();
        server.stop();
        if (truth) truth->stop();
        if (mavlink) mavlink->stop();
      });
  if (area) area->clear();
  for (const auto& [id, p] : pipelines) dropped_total += p->dropped();
  pipelines.clear();
  // Answers still queued for the network thread when it stopped are answered but not sent.
  io.restart();
  io.poll();
  spdlog::info("stopped after {} frames: {} answered, {} dropped (newest frame wins){}",
               frames_total, answered_total, dropped_total, mavlink_status());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ground_station::keep_freed_memory();
  CLI::App app{"alight ground station: answers drones' camera frames with target states over TCP"};
  app.set_version_flag("--version", ALIGHT_VERSION);
  common::CommonOptions opts;
  common::add_common_options(app, opts, common::config_dir() + "/ground_station.yaml");
  bool help_params = false;
  app.add_flag("--help-params", help_params,
               "list every configuration key with its default, unit and range");
  auto* serve_cmd = app.add_subcommand("serve",
                                       "run the server (the default command); in a terminal, keys "
                                       "command the drone: s start, l land, a abort, k k "
                                       "kill, tab next drone, q q quit");
  ServeOptions serve_opts;
  // serve's options are its own (serve --help lists them); the same options before the
  // command, or with no command, are the older spelling and keep working, unlisted.
  const auto add_serve_options = [&serve_opts](CLI::App& on, const std::string& group) {
    on.add_option(
          "--kf", serve_opts.kf_file,
          "Kalman filter preset (YAML; a relative path: from the working directory, else config/); "
          "--set kf.KEY=VALUE overrides it")
        ->capture_default_str()
        ->group(group);
    on.add_option("--video", serve_opts.video,
                  "write the annotated camera view (detections, marker used, prediction) to "
                  "this .mp4 (H.264) or .avi (Motion-JPEG)")
        ->group(group);
    on.add_flag("--view", serve_opts.view,
                "show the annotated camera view live, when there is a display")
        ->group(group);
    on.add_flag("--no-console", serve_opts.no_console,
                "no operator keys or status area, even in a terminal (a plain log)")
        ->group(group);
    on.add_option("--port-file", serve_opts.port_file,
                  "once listening, write the link's TCP port to this file (with link.port=0, any "
                  "free port: for "
                  "scripts that start several stations at once)")
        ->group(group);
    on.add_option("--mavlink", serve_opts.mavlink,
                  "send each answer as a MAVLink LANDING_TARGET to udp://HOST:PORT or "
                  "serial:///dev/DEVICE:BAUD "
                  "(sets mavlink.output; the mavlink section says in which autopilot's form)")
        ->group(group);
    on.add_option("--record", serve_opts.record,
                  "record every message, mocap sample and event to DIR/ground_station-<time>.alog")
        ->group(group);
  };
  add_serve_options(*serve_cmd, "Options");
  add_serve_options(app, "");
  serve_cmd->footer(
      "The common options (--config, --set, --log-level, --log-file, --key, --insecure; "
      "ground_station --help) may follow serve too.");
  auto* mocap_cmd = app.add_subcommand(
      "mocap", "print the poses of motion-capture bodies, to check a lab's setup");
  ground_station::MocapCommandOptions mocap_opts;
  mocap_cmd->add_option("--server", mocap_opts.server,
                        "VRPN server HOST[:PORT] (default: mocap.server)");
  mocap_cmd->add_option("--body", mocap_opts.bodies, "tracker NAME or NAME@SENSOR (repeatable)")
      ->required();
  mocap_cmd->add_option("--mode", mocap_opts.mode, "udp (VRPN's default) or tcp");
  mocap_cmd->add_option("--frame", mocap_opts.frame, "the mocap axes: ned, z_up or y_up");
  auto* detect_cmd =
      app.add_subcommand("detect", "detect the marker in images and print one JSON line per image");
  ground_station::DetectCommandOptions detect_opts;
  detect_opts.camera_file = common::config_dir() + "/camera_ardrone2_bottom.yaml";
  detect_opts.layout_file = common::config_dir() + "/marker_earuco.yaml";
  detect_cmd->add_option("--camera", detect_opts.camera_file, "camera calibration (OpenCV YAML)")
      ->capture_default_str();
  detect_cmd->add_option("--layout", detect_opts.layout_file, "marker layout (YAML)")
      ->capture_default_str();
  detect_cmd->add_option("--altitude", detect_opts.altitude_m,
                         "drone altitude for the marker choice, m (default: from the pose)");
  detect_cmd->add_option("--selection", detect_opts.selection, "paper, hysteresis or joint")
      ->capture_default_str();
  detect_cmd->add_option("images", detect_opts.images, "image files")->required();
  auto* marker_cmd =
      app.add_subcommand("marker", "write a print-ready page of the marker layout at true scale");
  ground_station::MarkerCommandOptions marker_opts;
  marker_opts.layout_file = detect_opts.layout_file;
  marker_cmd->add_option("--layout", marker_opts.layout_file, "marker layout (YAML)")
      ->capture_default_str();
  marker_cmd->add_option("--out", marker_opts.out, "output file: .svg, .pdf or .png")->required();
  marker_cmd->add_option("--dpi", marker_opts.dpi, "resolution of a .png")->capture_default_str();
  marker_cmd
      ->add_option("--paper", marker_opts.paper,
                   "paper to print on (" + ground_station::vision::paper_names() +
                       "); a plate larger than the paper is printed in tiles, one page each (.svg "
                       "and .png: one file a page)")
      ->capture_default_str();
  auto* calibrate_cmd = app.add_subcommand(
      "calibrate", "calibrate the camera from images of a chessboard or ChArUco board");
  ground_station::CalibrateCommandOptions cal;
  calibrate_cmd->add_option("--board", cal.board, "chessboard or charuco")->capture_default_str();
  calibrate_cmd->add_option("--squares-x", cal.squares_x, "squares along the board's width")
      ->capture_default_str();
  calibrate_cmd->add_option("--squares-y", cal.squares_y, "squares along its height")
      ->capture_default_str();
  calibrate_cmd->add_option("--square", cal.square_m, "side of a square as printed, m")
      ->capture_default_str();
  calibrate_cmd->add_option("--marker", cal.marker_m, "ChArUco: side of a marker, m")
      ->capture_default_str();
  calibrate_cmd->add_option("--dictionary", cal.dictionary, "ChArUco: ArUco dictionary")
      ->capture_default_str();
  calibrate_cmd->add_option("--out", cal.out, "calibration file to write (YAML)")->required();
  calibrate_cmd->add_option("images", cal.images, "board images")->required();
  auto* log_cmd = app.add_subcommand("log", "read a flight recorder file (serve --record, drone_app --record)");
  log_cmd->require_subcommand(1);
  auto* log_info_cmd = log_cmd->add_subcommand("info", "duration, record counts, rates and gaps of each stream");
  ground_station::LogInfoOptions log_info;
  log_info_cmd->add_option("file", log_info.file, "the .alog file")->required();
  auto* log_export_cmd = log_cmd->add_subcommand(
      "export",
      "one CSV per stream (PlotJuggler, pandas, a spreadsheet), or MCAP with Foxglove's schemas");
  ground_station::LogExportOptions log_export;
  ground_station::LogMcapOptions log_mcap;
  ground_station::LogImagesOptions log_images;
  log_export_cmd->add_option("file", log_export.file, "the .alog file")->required();
  auto* export_to = log_export_cmd->add_option_group("output", "one or more");
  export_to->add_option("--csv", log_export.csv_dir, "directory for the CSV files");
  export_to->add_option("--mcap", log_mcap.out, "MCAP file to write (Foxglove opens it)");
  export_to->add_option(
      "--images", log_images.dir,
      "directory for the camera's frames as PNG (to calibrate the camera from them)");
  export_to->require_option(1, 3);
  log_export_cmd->add_option("--every", log_images.every, "--images: every Nth frame")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  bool export_force = false;
  log_export_cmd->add_flag(
      "--force", export_force,
      "replace the --mcap file, or write into an --images directory that holds files");
  auto* log_plot_cmd = log_cmd->add_subcommand("plot", "the demo's figures (PNG) from a log");
  ground_station::LogPlotOptions log_plot;
  log_plot_cmd->add_option("file", log_plot.file, "the .alog file")->required();
  log_plot_cmd->add_option("--out", log_plot.out_dir, "directory for the PNGs (default: FILE-plots/)");
  auto* replay_cmd = app.add_subcommand(
      "replay", "run the ground pipeline on a recorded flight's frames; compare with the live answers and the mocap");
  ground_station::ReplayOptions replay;
  replay_cmd->add_option("file", replay.file, "a ground_station .alog file")->required();
  replay_cmd->add_option("--kf", replay.kf_file,
                         "another filter preset (default: the recorded run's; a relative path: "
                         "from the working directory, else config/)");
  replay_cmd->add_option("--json", replay.json, "also write the figures to this JSON file");
  auto* command_cmd = app.add_subcommand(
      "command", "send start, land, abort or kill to a drone through the running ground station");
  ground_station::CommandOptions command_opts;
  command_cmd->add_option("kind", command_opts.kind, "start, land, abort or kill")
      ->required()
      ->check(CLI::IsMember({"start", "land", "abort", "kill"}));
  command_cmd->add_option("--drone", command_opts.drone, "the drone's id (default: the only one connected)");
  command_cmd->add_option("--server", command_opts.server, "HOST[:PORT] of the ground station (default: link.*)");
  command_cmd->add_option("--timeout", command_opts.timeout_s, "seconds to wait for the drone's answer")
      ->check(CLI::Range(0.1, 120.0))
      ->capture_default_str();
  auto* keygen_cmd = app.add_subcommand("keygen", "make a new pre-shared key for the signed link (a file of mode 0600)");
  std::string keygen_file;
  keygen_cmd->add_option("file", keygen_file, "the key file to create (never replaced)")->required();
  auto* tune_cmd = app.add_subcommand(
      "tune", "search the filter's Q, R, P0 scale, N and missed-detection policy on recorded flights");
  ground_station::TuneOptions tune;
  tune_cmd->add_option("files", tune.files, "ground_station .alog files")->required();
  tune_cmd->add_option("--kf", tune.kf_file,
                       "the preset to start from (default: the first log's; a relative path: from "
                       "the working directory, else config/)");
  tune_cmd->add_option("--space", tune.space, std::string("what to search, NAME=LO:HI,... (default: ") +
                                                  ground_station::tuning::kDefaultSpace + ")");
  tune_cmd->add_option("--holdout", tune.holdout, "fraction held out to check for over-fitting")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  tune_cmd->add_option("--max-evals", tune.max_evals, "evaluations per N and policy")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  tune_cmd->add_option("--jobs", tune.jobs, "threads (default: every core)")->check(CLI::Range(0, 256));
  tune_cmd->add_option("--out", tune.out,
                       "the preset to write (default: kf_tuned.yaml in the working directory)");
  tune_cmd->add_flag("--force", tune.force, "replace --out if it exists");
  tune_cmd->add_option("--json", tune.json, "also write the figures to this JSON file");
  auto* rig_cmd =
      app.add_subcommand("calibrate-rig",
                         "from drone_app logs of a flight over the marker: the camera's mount in "
                         "the drone's mocap body, the images' "
                         "stamp offset and the marker's place in the platform's mocap body");
  ground_station::CalibrateRigOptions rig;
  rig_cmd->add_option("files", rig.files, "drone_app .alog files (drone_app --record DIR)")
      ->required();
  rig_cmd->add_option("--intrinsics", rig.intrinsics_out,
                      "also estimate the camera's focal lengths, principal point and k1 (k2 kept), "
                      "and write them to "
                      "this calibration file");
  rig_cmd->add_flag("--force", rig.force, "replace the --intrinsics file if it exists");
  // The common options (--key, --config, --set, --log-level) may also follow these.
  for (auto* sub : {serve_cmd, command_cmd, replay_cmd, tune_cmd, rig_cmd}) sub->fallthrough();
  app.require_subcommand(0, 1);
  if (const auto code = common::parse_command_line(app, argc, argv)) return *code;

  try {
    common::setup_logging("ground", opts.log_level, opts.log_file);
    if (help_params) {
      std::printf("%s%s%s%s%s", protocol::server_param_table().describe().c_str(),
                  protocol::vrpn::mocap_param_table().describe().c_str(),
                  common::camera_param_table().describe().c_str(),
                  ground_station::estimation::filter_param_table().describe().c_str(),
                  protocol::mavlink::mavlink_param_table().describe().c_str());
      return 0;
    }
    if (mocap_cmd->parsed()) return ground_station::run_mocap_command(opts, mocap_opts);
    if (log_info_cmd->parsed()) return ground_station::run_log_info(log_info);
    if (log_export_cmd->parsed()) {
      if (!log_export.csv_dir.empty()) {
        if (const int rc = ground_station::run_log_export(log_export); rc != 0) return rc;
      }
      if (!log_mcap.out.empty()) {
        log_mcap.file = log_export.file;
        log_mcap.force = export_force;
        if (const int rc = ground_station::run_log_export_mcap(log_mcap); rc != 0) return rc;
      }
      if (log_images.dir.empty()) return 0;
      log_images.file = log_export.file;
      log_images.force = export_force;
      return ground_station::run_log_export_images(log_images);
    }
    if (log_plot_cmd->parsed()) return ground_station::run_log_plot(log_plot);
    if (tune_cmd->parsed()) return ground_station::run_tune(tune);
    if (rig_cmd->parsed()) {
      rig.config_file = opts.config_file;
      rig.overrides = opts.overrides;
      return ground_station::run_calibrate_rig(rig);
    }
    if (command_cmd->parsed()) return ground_station::run_command(opts, command_opts);
    if (keygen_cmd->parsed()) {
      if (const auto why = protocol::auth::create_key_file(keygen_file); !why.empty()) {
        spdlog::critical("keygen: {}", why);
        return 1;
      }
      std::printf("wrote %s (32 random bytes, mode 0600). Copy it to the drone as securely as you would a password, "
                  "then give both sides --key FILE.\n", keygen_file.c_str());
      return 0;
    }
    if (replay_cmd->parsed()) {
      replay.overrides = opts.overrides;
      return ground_station::run_replay(replay);
    }
    if (detect_cmd->parsed()) return ground_station::run_detect_command(detect_opts);
    if (marker_cmd->parsed()) return ground_station::run_marker_command(marker_opts);
    if (calibrate_cmd->parsed()) return ground_station::run_calibrate_command(cal);
    return serve(opts, serve_opts);
  } catch (const common::ConfigError& e) {
    spdlog::critical("configuration error: {}", e.what());
    return common::kExitUsage;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return common::kExitFailure;
  }
}
