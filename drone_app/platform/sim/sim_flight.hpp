#pragma once

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

#include "common/clock.hpp"
#include "drone_app/command_latch.hpp"
#include "drone_app/control/control_params.hpp"
#include "drone_app/flight_core.hpp"
#include "drone_app/flight_runner.hpp"
#include "drone_app/mocap_pose_source.hpp"
#include "drone_app/platform/sim/autopilot_link.hpp"
#include "drone_app/platform/sim/flight_report.hpp"
#include "drone_app/platform/sim/in_process_mocap.hpp"
#include "drone_app/platform/sim/precland_autopilot.hpp"
#include "drone_app/platform/sim/sim_devices.hpp"
#include "drone_app/pose_history.hpp"
#include "protocol/image_codec.hpp"
#include "protocol/link/link_client.hpp"
#include "protocol/vrpn/mocap_client.hpp"
#include "protocol/vrpn/mocap_server.hpp"
#include "sim/world.hpp"

// drone_app's sim platform: the simulated world stepped at 1 kHz on one
// thread, and the camera's frames sent to an ordinary ground station over the real link; the
// world's mocap is served to it over VRPN. Two time modes:
//  - paced: sim time follows wall time times `speed`, and the drone flies its own runtime:
//    FlightRunner's control, camera and reporter threads on simulated devices that the world
//    feeds (IMU, motors, camera, sonar, battery), its pose and the platform's from its own
//    VRPN client, its frames JPEG-encoded and sent by its camera thread, answers applied when
//    they arrive: as in flight. With the scenario's paced_delays, the mocap server also holds
//    each sample back by the scenario's mocap latency, and an answer is applied no sooner than
//    the scenario's link delay after its frame's capture, or lost as the scenario says: on
//    top of the sockets' own.
//  - lockstep: the flight core is stepped at the control rate from the world's own loop;
//    each frame waits for its answer, which is applied the link's delay (the scenario's,
//    drawn per answer) after the frame's true capture, or lost as the scenario says; the
//    drone's mocap is decoded in-process. Deterministic for a seed while the ground station
//    answers. While the link is down nothing can be waited for, so time runs at wall pace
//    until it is back (the drone's failsafes run on that time).
namespace alight::drone_app::sim_platform {

// Simulated time as a clock the link, VRPN and runner threads can read: wall time since an
// anchor, times the speed, from the sim time at that anchor. Once the world says where it is
// (paced runs, every step), it is also never ahead of the world: a thread that reads it or
// sleeps on it sees no instant the world has not reached, however slow the world runs.
class SimClock final : public common::Clock {
 public:
  SimClock();
  common::Nanos now() const override;
  void sleep_until(common::Nanos deadline) override;
  // From now on, sim time `sim` runs at `speed` times wall time.
  void anchor(common::Nanos sim, double speed);
  // The world's time, from its thread: the bound on now() from then on, until release().
  void world_at(common::Nanos t);
  void release();
  // The time by the wall alone: what the world keeps its pace against.
  common::Nanos paced() const;
  // Sim time t_s (from the run's start) on this clock's time line.
  static common::Nanos at(double t_s) { return common::from_seconds(kEpochS + t_s); }
  static double seconds(common::Nanos n) { return common::to_seconds(n) - kEpochS; }
  static constexpr double kEpochS = 1.0;  // sim time 0 is 1 s on the drone's clock: never 0

 private:
  common::Nanos by_wall(common::Nanos wall) const;  // with mu_ held

  common::SteadyClock wall_;
  mutable std::mutex mu_;
  std::condition_variable cv_;  // the world moved, or the anchor did
  common::Nanos wall_anchor_{0}, sim_anchor_{0};
  double speed_ = 1.0;
  bool bounded_ = false;
  common::Nanos world_{0};
};

struct SimOptions {
  bool lockstep = false;
  double speed = 1.0;             // paced mode
  double answer_timeout_s = 2.0;  // lockstep: a frame's answer is given up after this (wall)
  double connect_timeout_s = 30;  // lockstep: how long to wait for the ground station at the start
  double mocap_connect_timeout_s = 5;  // lockstep: then for its mocap client
  double physics_hz = 1000;
  bool jpeg = true;
  int jpeg_quality = 85;
  double battery_full_v = 12.4, battery_empty_v = 10.0, battery_life_s = 720;
  double battery_low_v = 10.2;
  double log_period_s = 0.02;     // flight.csv rows
  // The runner section's: each image with its instant's pose, and the marker in the
  // platform's mocap body.
  bool pose_at_stamp = false;
  double stamp_offset_s = 0;
  std::vector<double> target_marker_offset_m = {0, 0};
  double target_marker_yaw_deg = 0;
  // Lockstep: fly as a PX4 vehicle's precision landing does, on the LANDING_TARGETs the
  // station sends to SimLinks::autopilot, instead of on drone_app's own flight core.
  bool autopilot = false;
  PreclandParams precland;
};

struct SimLinks {
  protocol::LinkClient& link;
  protocol::vrpn::MocapServer& mocap_server;
  protocol::vrpn::MocapClient* mocap_client;  // paced mode: the drone's own VRPN client
  protocol::vrpn::AxisTransform mocap_axes;   // the mocap system's axes, as configured
  // Lockstep: each pose the in-process mocap delivers (to the drone's recorder, as the paced
  // mode's client hands it its poses).
  std::function<void(const protocol::vrpn::BodyPose&)> on_pose = {};
  // Lockstep: the link's and the mocap server's io_context, which the world's thread runs
  // itself between its steps and while it waits for an answer. A thread of its own would be
  // woken for every mocap sample and every frame and answer, and each hand-over between it and
  // the world's thread costs a context switch: on one core, a tenth of the run.
  boost::asio::io_context* io = nullptr;
  // SimOptions::autopilot: where the station's LANDING_TARGETs come in.
  AutopilotUdp* autopilot = nullptr;
};

class SimFlight {
 public:
  SimFlight(const sim::Scenario& scenario, sim::World& world, FlightCore& core, const control::ControlConfig& control,
            SimLinks links, SimClock& clock, SimOptions options);

  // Runs to the end (landed, failed, timed out, or stop set); returns the summary.
  Summary run(const std::atomic<bool>& stop);
  const FlightReport& report() const { return report_; }

  // From the link's thread (lockstep: the world's, while it runs the io_context).
  void on_target(const protocol::TargetState& t);
  void on_command(const protocol::Command& c);

 private:
  // What the scenario's link does to a frame's answer (lockstep).
  struct Fate {
    double due_s = 0;   // when it is applied: the frame's true mid-exposure plus the link's delay
    bool lost = false;  // never applied
  };
  struct Answer {
    protocol::TargetState t;
    double wall_rtt_ms;
    double arrived_s;  // sim time
    mission::State state_at_capture;
    Fate fate;
  };
  struct Sent {
    common::Nanos wall;    // handed to the link, wall clock
    mission::State state;  // the mission's state when it was taken
    Fate fate;
  };
  // The frame as the link carries it (JPEG-encoded when configured), and its sending.
  // Stamped stamp_ns, which is the shot's own but where pose_at_stamp moves it.
  protocol::ImageFrame frame_of(const sim::CameraShot& shot, int64_t stamp_ns,
                                const std::optional<hal::PoseSample>& pose,
                                const std::optional<hal::PoseSample>& target,
                                std::optional<double> sonar);
  void send_frame(protocol::ImageFrame f, Fate fate);
  void remember_sent(uint32_t seq, Fate fate);  // for its answer's round trip, state and fate
  bool wait_answer(uint32_t seq);
  // Lockstep: waits for the answers due by due_by_s (a frame's is due the link's latency
  // after its capture) that have not come yet. The world flies on until then, so the station
  // works on a frame while the world draws the next; the answer is applied at the same
  // simulated time as if the world had stopped for it.
  void await_answers(double due_by_s, bool link_up);
  void take_answers(double now_s);
  // Autopilot mode: the LANDING_TARGET the station sent with an answer that saw the marker,
  // waited for (the io_context run) while it has not come; none after answer_timeout_s.
  std::optional<Eigen::Vector3d> landing_target_of_answer();
  // Lockstep: the drone's and the platform's mocap as the in-process client has them.
  std::optional<hal::PoseSample> pose_now(double now_s);
  std::optional<TargetMocap> target_mocap() const;
  void pace(double t_s, bool link_up);
  // Lockstep: the io_context's handlers that are ready, run now (its sockets' and timers').
  void poll_io();
  // Lockstep: the io_context run for `wall` (or slept through, without one).
  void run_io_for(common::Nanos wall);
  // Paced: the mission's transitions that the runner's reporter handed over, into the report.
  void take_runner_events();

  sim::Scenario sc_;
  sim::World& world_;
  FlightCore& core_;
  control::ControlConfig control_;
  SimLinks links_;
  SimClock& clock_;
  SimOptions opt_;
  FlightReport report_;
  InProcessMocap in_process_;
  PoseHistory poses_,
      target_poses_;  // lockstep, pose_at_stamp: the drone's and the platform's, as they arrive
  // Paced: the drone's own runtime, on the world's devices and its own VRPN client.
  std::optional<MocapPoseSource> drone_pose_, target_pose_;
  SimImu imu_;
  SimMotors motors_;
  SimCamera camera_;
  SimAltimeter altimeter_;
  SimBattery battery_;
  std::optional<hal::Platform> devices_;
  std::unique_ptr<FlightRunner> runner_;
  std::vector<Event> runner_events_;  // guarded by mu_
  protocol::JpegEncoder encoder_;
  common::SteadyClock wall_;
  protocol::vrpn::AxisTransform to_mocap_;  // world to the mocap system's axes, for our server
  sim::DelayDistribution link_delay_;
  std::mt19937 link_rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  // Paced, with the scenario's delays: mocap samples held back until they are due.
  bool paced_delays() const { return !opt_.lockstep && sc_.paced_delays; }
  struct HeldSample {
    double due_s;
    const char* body;
    protocol::vrpn::FeedSample sample;
  };
  sim::OrderedDelay mocap_delay_;
  TargetMarkerOffset marker_;  // lockstep: opt_'s marker keys
  std::optional<PreclandAutopilot> autopilot_;
  std::optional<Eigen::Vector3d> landing_target_;  // applied this control cycle (autopilot mode)
  uint64_t landing_targets_missing_ = 0;
  bool landing_target_refused_told_ = false;
  std::deque<HeldSample> held_mocap_;

  std::mutex mu_;
  std::condition_variable cv_;
  std::map<uint32_t, Answer> arrived_;  // answers not yet taken by the loop
  std::map<uint32_t, Sent> sent_;        // frames waiting for their answer
  CommandLatch commands_;

  struct Due {
    double due_s;
    AnswerRow row;
    std::optional<Eigen::Vector3d> landing_target;  // autopilot mode: the one sent with it
  };
  std::deque<Due> pending_;  // answers waiting for their simulated latency
  struct Awaited {
    uint32_t seq;
    double due_s;
  };
  std::deque<Awaited> awaited_;  // lockstep: frames sent, their answers not yet waited for
  std::set<uint32_t> answered_;  // the frames whose answers have come (the latest 256)
  std::optional<protocol::TargetState> target_;
  int64_t target_received_ns_ = 0;
  double link_down_since_s_ = -1;
  bool behind_told_ = false;  // the world fell behind its pace: said once
  bool was_link_up_ = false;
  mission::State state_ = mission::State::kIdle;
  int frames_sent_ = 0, answers_lost_ = 0;
};

}  // namespace alight::drone_app::sim_platform
