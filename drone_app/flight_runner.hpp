#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "common/fixed_rate_loop.hpp"
#include "drone_app/command_latch.hpp"
#include "drone_app/flight_core.hpp"
#include "drone_app/hal/hal.hpp"
#include "drone_app/pose_history.hpp"
#include "protocol/link/link_client.hpp"

namespace alight::drone_app {

struct RunnerParams {
  double loop_rate_hz = 200;
  int realtime_priority = 0;    // > 0: the control thread asks for SCHED_FIFO at this priority
  bool lock_memory = false;     // and mlockall, so no page fault stalls a cycle
  bool jpeg = true;             // else GRAY8
  int jpeg_quality = 85;
  double battery_low_v = 10.2;  // AR.Drone 2: 3 cells
  bool moving_platform = false;
  double telemetry_period_s = 1.0;
  // Each image with the pose of the instant it shows, stamp_offset_s before its stamp, and
  // stamped so (ground_station calibrate-rig measures the offset); else with the newest pose.
  bool pose_at_stamp = false;
  double stamp_offset_s = 0;
  // The marker in the platform's mocap body (ground_station calibrate-rig measures it).
  std::vector<double> target_marker_offset_m = {0, 0};
  double target_marker_yaw_deg = 0;
};
// The runner section's marker keys (target_marker_offset_m, target_marker_yaw_deg), as
// to_target_mocap takes them.
TargetMarkerOffset target_marker_offset(const std::vector<double>& xy_m, double yaw_deg);

// The edges of the flight application: one fixed-rate control loop that
// pulls the newest samples of every device and steps FlightCore, and one camera thread that
// stamps each image with the drone's pose at capture, encodes it and hands it to the link
// (latest-wins). Target states and commands arrive from the link's thread into latest-value
// slots; a kill disarms the motors at once, from the link's thread, without waiting for the
// loop. The loop neither allocates nor does I/O: its transitions go into a fixed ring that a
// reporter thread drains to the log and to Telemetry, with the loop's statistics.
class FlightRunner {
 public:
  FlightRunner(hal::Platform& platform, FlightCore& core, protocol::LinkClient& link, RunnerParams params);
  ~FlightRunner();

  void start();
  void stop();
  // Each transition of the mission, with its time on the platform's clock, as the reporter
  // logs it (from the reporter's thread, after the loop took it). Set before start().
  void on_transition(std::function<void(int64_t time_ns, const mission::Transition&)> sink) {
    transition_sink_ = std::move(sink);
  }
  // The platform's own start (the simulator's operator), taken or refused as a start command
  // is: the acknowledgement, with no one to send it to.
  protocol::CommandAck start_mission();
  // Empty when a start would be taken now; else why not (the loop's last cycle: a pose, the
  // link, the IMU or the motors missing, or the mission already under way).
  std::string start_refused() const;

  // From the link's thread.
  void on_target(const protocol::TargetState& t);
  void on_command(const protocol::Command& c);
  void on_link(bool up);
  // The link's last heartbeat round trip, for Telemetry (from the thread that reads the link's stats).
  void on_link_rtt(int64_t rtt_ns) { link_rtt_ns_ = rtt_ns; }

  common::LoopStats loop_stats() const;
  mission::State state() const { return state_; }
  Eigen::Vector3d setpoint() const;  // the position the last cycle flew to
  uint64_t frames_sent() const { return frames_sent_; }
  std::thread::id control_thread_id() const { return control_thread_.get_id(); }
  uint64_t transitions_dropped() const { return transitions_dropped_; }

 private:
  struct LoggedTransition {
    int64_t time_ns;
    mission::Transition t;  // its reason is a view of the mission table's static text
  };
  void control_loop();
  void camera_loop();
  void report_loop();
  protocol::Telemetry telemetry(const common::LoopStats& s, const std::optional<hal::BatterySample>& battery) const;

  hal::Platform& hw_;
  FlightCore& core_;
  protocol::LinkClient& link_;
  RunnerParams p_;
  std::atomic<bool> running_{false};
  std::atomic<bool> control_done_{false};  // the control loop has ended: the reporter's last pass
  std::thread control_thread_, camera_thread_, report_thread_;

  mutable std::mutex mu_;  // guards the slots below and loop_stats_
  std::optional<protocol::TargetState> target_;
  int64_t target_received_ns_ = 0;
  common::LoopStats loop_stats_;
  std::optional<hal::BatterySample> battery_;  // the loop's last reading, for Telemetry
  Eigen::Vector3d setpoint_ = Eigen::Vector3d::Zero();
  CommandLatch commands_;
  std::atomic<bool> link_up_{false};
  bool armed_ = false;  // the control loop's
  std::atomic<int64_t> link_down_since_ns_{0};
  std::atomic<int64_t> link_rtt_ns_{0};
  std::atomic<mission::State> state_{mission::State::kIdle};
  std::atomic<uint64_t> frames_sent_{0};
  // Transitions from the loop to the reporter (guarded by mu_): a fixed ring, never resized.
  std::array<LoggedTransition, 64> ring_{};
  size_t ring_head_ = 0, ring_size_ = 0;
  std::atomic<uint64_t> transitions_dropped_{0};
  // FlightCore's faults (unusable inputs, a replaced command), guarded by mu_; the reporter
  // logs them at most once a second.
  uint64_t faults_ = 0;
  std::string_view last_fault_;
  // What stopped the drone from arming at the loop's last cycle (FlightOutputs::not_ready),
  // and at the last cycle that took a start and stayed idle; guarded by mu_.
  std::string_view not_ready_ = "the control loop has not run yet";
  std::string_view start_dropped_;
  std::string last_reason_ = "start-up";  // the reporter's
  std::function<void(int64_t, const mission::Transition&)> transition_sink_;
  // The loop's poses of the drone and of the platform, for the camera thread to pair its
  // images with (pose_at_stamp).
  std::mutex poses_mu_;
  PoseHistory poses_, target_poses_;
  TargetMarkerOffset marker_;
};

}  // namespace alight::drone_app
