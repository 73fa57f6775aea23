#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "protocol/clock_sync.hpp"
#include "protocol/mavlink/frame.hpp"
#include "protocol/mavlink/messages.hpp"

// The drone's pose as its autopilot estimates it, read from the autopilot's MAVLink stream: the
// images' pose on a companion computer of a PX4 or ArduPilot vehicle whose estimator the lab's
// mocap feeds, and what the mocap is checked against (common/frame_check). Two
// forms, as the autopilots stream them: LOCAL_POSITION_NED with ATTITUDE_QUATERNION (each
// position paired with the attitude of its instant, interpolated), or ODOMETRY alone. Each
// pose is stamped at the estimate's instant on our clock, through the link's TIMESYNC with the
// autopilot, or with its arrival until the clock is known. It listens on the link that carries
// the LANDING_TARGETs (LandingTargetLink::listen), which answers and sends the TIMESYNCs.
// Pure: the caller gives the frames and the time.
namespace alight::protocol::mavlink {

// One pose, turned into alight's world.
struct AutopilotPoseSample {
  int64_t time_ns = 0;  // the estimate's instant on our clock
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_world_body = Eigen::Vector3d::Zero();
};

struct AutopilotPoseConfig {
  uint8_t autopilot_component_id = 1;  // of the drone's system, whose frames the link passes on
  // The heading of alight's world x axis in the autopilot's local frame, clockwise from above
  // (the ground station's mavlink.world_yaw_deg): 0 where the mocap feeds it in the world's axes.
  double world_yaw_deg = 0;
  // A position is paired with attitudes at most this far from its instant.
  double max_attitude_gap_s = 0.05;
  // No pose for this long: the autopilot is asked to stream what is needed, and again at this
  // interval while none comes.
  double request_every_s = 2.0;
};

struct AutopilotPoseStats {
  uint64_t poses = 0;
  uint64_t refused = 0;          // not finite, not a rotation, or ODOMETRY in a frame not LOCAL_NED
  uint64_t unpaired = 0;         // a position with no attitude near its instant
  uint64_t stream_requests = 0;  // MAV_CMD_SET_MESSAGE_INTERVAL sent
  uint64_t streams_accepted = 0;  // and acknowledged MAV_RESULT_ACCEPTED
};

class AutopilotPose {
 public:
  explicit AutopilotPose(const AutopilotPoseConfig& config);

  // A frame of the drone's system received at now_ns (our clock), the autopilot's clock as the
  // link's TIMESYNC knows it: true where it was the autopilot's attitude, position or odometry
  // (used, or counted as refused or unpaired).
  bool on_frame(const Frame& f, const Message& m, int64_t now_ns, const ClockSync& autopilot_clock);

  // What to send the autopilot (target_system's autopilot component) at now_ns: where no pose
  // has come for request_every_s, MAV_CMD_SET_MESSAGE_INTERVAL for LOCAL_POSITION_NED at 30 Hz
  // and ATTITUDE_QUATERNION at 50 Hz (the rates of PX4's onboard mode; ArduPilot streams no
  // ATTITUDE_QUATERNION unless asked), again at that interval while none comes; nothing once
  // the autopilot has refused.
  std::vector<CommandLong> stream_requests(int64_t now_ns, uint8_t target_system);
  // The autopilot's refusal of those requests, as its MAV_RESULT ("MAV_RESULT_UNSUPPORTED");
  // empty where it has not refused.
  const std::string& refusal() const { return refusal_; }

  // The poses that came since the last take, oldest first.
  std::vector<AutopilotPoseSample> take();
  std::optional<AutopilotPoseSample> latest() const { return latest_; }
  const AutopilotPoseStats& stats() const { return stats_; }

 private:
  void on_attitude(const AttitudeQuaternion& a);
  void on_ack(const CommandAck& a);
  void on_position(const LocalPositionNed& p, int64_t now_ns, const ClockSync& clock);
  void on_odometry(const Odometry& o, int64_t now_ns, const ClockSync& clock);
  void add(int64_t time_ns, const Eigen::Vector3d& p_local, const Eigen::Quaterniond& q_local_body,
           const Eigen::Vector3d& v_local);

  AutopilotPoseConfig config_;
  Eigen::Quaterniond world_from_local_;
  struct Attitude {
    int64_t t_ns;  // autopilot boot time
    Eigen::Quaterniond q;
  };
  std::deque<Attitude> attitudes_;  // the last second's, oldest first
  std::vector<AutopilotPoseSample> taken_;
  std::optional<AutopilotPoseSample> latest_;
  AutopilotPoseStats stats_;
  int64_t last_pose_arrival_ns_ = -1;  // -1: none yet
  int64_t first_asked_ns_ = -1;        // stream_requests' first call
  int64_t last_request_ns_ = -1;
  std::string refusal_;
};

}  // namespace alight::protocol::mavlink
