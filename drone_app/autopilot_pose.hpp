#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "drone_app/hal/hal.hpp"
#include "protocol/mavlink/frame.hpp"
#include "protocol/mavlink/messages.hpp"
#include "protocol/mavlink/timesync.hpp"

// The drone's pose as its autopilot estimates it, read from the autopilot's MAVLink stream: for
// a companion computer on a PX4 or ArduPilot vehicle whose estimator the lab's mocap feeds. Two
// forms, as the autopilots stream them: LOCAL_POSITION_NED with ATTITUDE_QUATERNION (each
// position paired with the attitude of its instant, interpolated), or ODOMETRY alone. Each
// pose is stamped at the estimate's instant on our clock, through TIMESYNC with the autopilot,
// or with its arrival until the clock is known. Pure: the caller moves the bytes and gives the
// time.
namespace alight::drone_app {

struct AutopilotPoseConfig {
  uint8_t autopilot_system_id = 1, autopilot_component_id = 1;
  uint8_t system_id = 1, component_id = 191;  // ours: the companion's, on the same vehicle
  // The heading of alight's world x axis in the autopilot's local frame, clockwise from above
  // (the ground station's mavlink.world_yaw_deg): 0 where the mocap feeds it in the world's axes.
  double world_yaw_deg = 0;
  // A position is paired with attitudes at most this far from its instant.
  double max_attitude_gap_s = 0.05;
};

struct AutopilotPoseStats {
  uint64_t poses = 0;
  uint64_t other_senders = 0;  // frames of another system or component
  uint64_t refused = 0;        // not finite, not a rotation, or ODOMETRY in a frame not LOCAL_NED
  uint64_t unpaired = 0;       // a position with no attitude near its instant
};

class AutopilotPose {
 public:
  explicit AutopilotPose(const AutopilotPoseConfig& config);

  // Bytes from the autopilot, received at now_ns (our clock): what to send back (answers to
  // its TIMESYNC requests).
  std::vector<uint8_t> receive(std::span<const uint8_t> bytes, int64_t now_ns);
  // A TIMESYNC request to the autopilot, to send about once a second.
  std::vector<uint8_t> timesync_request(int64_t now_ns);

  // The poses that came since the last take, oldest first.
  std::vector<hal::PoseSample> take();
  std::optional<hal::PoseSample> latest() const { return latest_; }
  bool clock_known() const { return timesync_.clock().valid(); }
  const AutopilotPoseStats& stats() const { return stats_; }
  const protocol::mavlink::ParserStats& parser_stats() const { return parser_.stats(); }

 private:
  void on_attitude(const protocol::mavlink::AttitudeQuaternion& a);
  void on_position(const protocol::mavlink::LocalPositionNed& p, int64_t now_ns);
  void on_odometry(const protocol::mavlink::Odometry& o, int64_t now_ns);
  // The autopilot's boot time (ns) on our clock; arrival until the clock is known.
  int64_t local_time(int64_t autopilot_ns, int64_t now_ns) const;
  void add(int64_t time_ns, const Eigen::Vector3d& p_local, const Eigen::Quaterniond& q_local_body,
           const Eigen::Vector3d& v_local);

  AutopilotPoseConfig config_;
  Eigen::Quaterniond world_from_local_;
  protocol::mavlink::Parser parser_;
  protocol::mavlink::TimesyncExchange timesync_;
  uint8_t sequence_ = 0;
  struct Attitude {
    int64_t t_ns;  // autopilot boot time
    Eigen::Quaterniond q;
  };
  std::deque<Attitude> attitudes_;  // the last second's, oldest first
  std::vector<hal::PoseSample> taken_;
  std::optional<hal::PoseSample> latest_;
  AutopilotPoseStats stats_;
};

}  // namespace alight::drone_app
