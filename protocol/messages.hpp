#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

// The messages between drone_app and ground_station: plain structs with units
// and frames in the comments. Times are nanoseconds on the clock named in the field; positions
// in the world frame (x forward, y right, z down, metres); quaternions rotate body to world.
namespace alight::protocol {

inline constexpr uint8_t kProtocolVersion = 2;
// The oldest version whose messages the logs' reader still decodes: the link speaks only
// kProtocolVersion. Version 1's ImageFrame ends at its pixels (no platform pose).
inline constexpr uint8_t kOldestReadableVersion = 1;

enum class MessageType : uint8_t {
  kHello = 1,
  kHeartbeat = 2,
  kImageFrame = 3,
  kTargetState = 4,
  kTelemetry = 5,
  kCommand = 6,
  kCommandAck = 7,
};

enum class Role : uint8_t { kDrone = 1, kGroundStation = 2, kConsole = 3 };

// First message each side sends on a connection.
struct Hello {
  Role role = Role::kDrone;
  uint8_t protocol_version = kProtocolVersion;
  std::string drone_id;         // e.g. "ardrone2-01"; at most 64 bytes
  std::string camera_model_id;  // calibration the images were taken with; at most 64 bytes
  std::string software;         // program name and version; at most 64 bytes
  // Random for each connection when the link is signed (all zero when not): the peer signs
  // everything it sends on this connection with it, so nothing recorded elsewhere replays here.
  std::array<uint8_t, 16> session_nonce{};
  bool operator==(const Hello&) const = default;
};

// Sent by each side every heartbeat period. Carries what a TIMESYNC exchange needs, so both
// sides estimate the round trip and the offset between the two clocks (see ClockSync).
struct Heartbeat {
  int64_t send_time_ns = 0;   // sender's clock when sent
  int64_t echo_time_ns = 0;   // send_time_ns of the last heartbeat received from the peer; 0: none
  int64_t echo_hold_ns = 0;   // sender's time between receiving that heartbeat and this send
  bool operator==(const Heartbeat&) const = default;
};

enum class PixelFormat : uint8_t { kGray8 = 1, kUyvy = 2, kJpeg = 3 };

// One camera image with the drone's state at capture.
struct ImageFrame {
  int64_t capture_time_ns = 0;  // drone's clock, middle of the exposure
  uint32_t frame_seq = 0;       // camera frame counter
  uint16_t width = 0;           // px
  uint16_t height = 0;          // px
  PixelFormat format = PixelFormat::kGray8;
  bool pose_valid = false;      // p/q/v below come from a fresh mocap sample
  bool altitude_valid = false;  // altitude_m comes from a fresh sonar echo
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();  // m, world
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_world_body = Eigen::Vector3d::Zero();  // m/s, world
  double altitude_m = 0;        // sonar: height of the camera above what it sees, m, up positive
  std::vector<uint8_t> pixels;  // GRAY8: w*h; UYVY: 2*w*h; JPEG: the compressed stream
  // The platform's mocap body at the instant of the drone's pose above, from the same mocap:
  // the station checks the images' stamps against it. Since protocol version 2; a version 1
  // frame (in an older log) has none, and reads with target_pose_valid false.
  bool target_pose_valid = false;
  Eigen::Vector3d p_world_target = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_target = Eigen::Quaterniond::Identity();
  bool operator==(const ImageFrame& o) const;
};

enum class MarkerUsed : uint8_t { kNone = 0, kOuter = 1, kInner = 2, kJoint = 3 };

using Vector8d = Eigen::Matrix<double, 8, 1>;

// The ground station's answer to one ImageFrame. State vectors are in the estimator's order
// [x y z psi vx vy vz omega]: target position (m, world) and heading (rad), then their rates.
struct TargetState {
  int64_t capture_time_ns = 0;  // echo of ImageFrame::capture_time_ns (drone's clock)
  uint32_t frame_seq = 0;       // echo of ImageFrame::frame_seq
  bool detected = false;        // a marker was measured in this frame
  bool filter_valid = false;    // the filter has been initialised; states below are meaningful
  MarkerUsed marker_used = MarkerUsed::kNone;
  uint16_t marker_id = 0;       // dictionary id of the marker used (0 when none)
  Eigen::Vector4d measured = Eigen::Vector4d::Zero();  // [Tx Ty Tz psi] in world, this frame
  Vector8d filtered = Vector8d::Zero();                // s_{k|k}
  Vector8d predicted = Vector8d::Zero();               // s_{k|k+N}, N-step prediction
  uint8_t prediction_steps = 0;                        // N
  double prediction_horizon_s = 0;                     // time the prediction is ahead of capture
  Vector8d covariance_diag = Vector8d::Zero();         // diag(P_{k|k})
  // Ground-side time spent on this frame, ns (ground station's clock).
  int64_t decode_ns = 0;
  int64_t detect_ns = 0;
  int64_t pose_ns = 0;
  int64_t filter_ns = 0;
  int64_t total_ns = 0;  // frame received -> answer written
  bool operator==(const TargetState&) const = default;
};

// The drone's periodic status.
struct Telemetry {
  int64_t time_ns = 0;           // drone's clock
  uint8_t mission_phase = 0;     // drone_app's mission state, as its enum's value
  std::string phase_name;        // its name, so a console needs no table; at most 32 bytes
  std::string last_transition;   // reason of the last transition; at most 160 bytes
  float loop_rate_hz = 0;        // achieved control-loop rate
  float loop_jitter_p50_us = 0;
  float loop_jitter_p99_us = 0;
  float loop_jitter_max_us = 0;
  uint32_t loop_overruns = 0;
  float battery_v = 0;           // V
  float battery_fraction = 0;    // 0..1
  float link_rtt_ms = 0;         // from heartbeats
  bool operator==(const Telemetry&) const = default;
};

enum class CommandKind : uint8_t { kStartMission = 1, kLand = 2, kAbort = 3, kKill = 4 };

// An operator's command to the drone. Never dropped by the link.
struct Command {
  uint32_t command_id = 0;  // chosen by the sender; echoed in CommandAck
  CommandKind kind = CommandKind::kAbort;
  std::string drone_id;     // the drone meant; empty: whichever drone receives it
  bool operator==(const Command&) const = default;
};

struct CommandAck {
  uint32_t command_id = 0;
  CommandKind kind = CommandKind::kAbort;
  bool accepted = false;
  std::string reason;  // at most 160 bytes
  bool operator==(const CommandAck&) const = default;
};

using Message = std::variant<Hello, Heartbeat, ImageFrame, TargetState, Telemetry, Command, CommandAck>;

MessageType type_of(const Message& m);
const char* name_of(MessageType t);

}  // namespace alight::protocol
