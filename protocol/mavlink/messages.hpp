#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <variant>
#include <vector>

#include "protocol/mavlink/frame.hpp"

// The few MAVLink messages alight speaks, from their definitions in MAVLink's common.xml and
// minimal.xml: each struct's fields in the definition's units, and its payload written in
// MAVLink's order (the base fields by type size, largest first, then the extensions as
// declared), little-endian.
namespace alight::protocol::mavlink {

struct Heartbeat {  // id 0
  static constexpr uint32_t kId = 0;
  uint32_t custom_mode = 0;
  uint8_t type = 0;       // MAV_TYPE
  uint8_t autopilot = 0;  // MAV_AUTOPILOT
  uint8_t base_mode = 0;
  uint8_t system_status = 0;  // MAV_STATE
  uint8_t mavlink_version = 3;
  bool operator==(const Heartbeat&) const = default;
};

struct Timesync {  // id 111
  static constexpr uint32_t kId = 111;
  int64_t tc1 = 0;  // ns; 0 in a request
  int64_t ts1 = 0;  // ns
  uint8_t target_system = 0;
  uint8_t target_component = 0;
  bool operator==(const Timesync&) const = default;
};

struct AttitudeQuaternion {  // id 31
  static constexpr uint32_t kId = 31;
  uint32_t time_boot_ms = 0;
  float q1 = 1, q2 = 0, q3 = 0, q4 = 0;               // w, x, y, z
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  // rad/s
  std::array<float, 4> repr_offset_q{};
  bool operator==(const AttitudeQuaternion&) const = default;
};

struct LocalPositionNed {  // id 32
  static constexpr uint32_t kId = 32;
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;     // m
  float vx = 0, vy = 0, vz = 0;  // m/s
  bool operator==(const LocalPositionNed&) const = default;
};

struct LandingTarget {  // id 149
  static constexpr uint32_t kId = 149;
  uint64_t time_usec = 0;
  float angle_x = 0, angle_y = 0;  // rad
  float distance = 0;              // m
  float size_x = 0, size_y = 0;    // rad
  uint8_t target_num = 0;
  uint8_t frame = 0;          // MAV_FRAME
  float x = 0, y = 0, z = 0;  // m
  std::array<float, 4> q{};
  uint8_t type = 0;  // LANDING_TARGET_TYPE
  uint8_t position_valid = 0;
  bool operator==(const LandingTarget&) const = default;
};

struct Odometry {  // id 331
  static constexpr uint32_t kId = 331;
  uint64_t time_usec = 0;
  float x = 0, y = 0, z = 0;
  std::array<float, 4> q{};
  float vx = 0, vy = 0, vz = 0;
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 21> pose_covariance{};
  std::array<float, 21> velocity_covariance{};
  uint8_t frame_id = 0;
  uint8_t child_frame_id = 0;
  uint8_t reset_counter = 0;
  uint8_t estimator_type = 0;
  int8_t quality = 0;
  bool operator==(const Odometry&) const = default;
};

struct CommandLong {  // id 76
  static constexpr uint32_t kId = 76;
  std::array<float, 7> param{};  // param1 .. param7
  uint16_t command = 0;          // MAV_CMD
  uint8_t target_system = 0;
  uint8_t target_component = 0;
  uint8_t confirmation = 0;
  bool operator==(const CommandLong&) const = default;
};

struct CommandAck {  // id 77
  static constexpr uint32_t kId = 77;
  uint16_t command = 0;  // MAV_CMD
  uint8_t result = 0;    // MAV_RESULT
  uint8_t progress = 0;
  int32_t result_param2 = 0;
  uint8_t target_system = 0;
  uint8_t target_component = 0;
  bool operator==(const CommandAck&) const = default;
};

using Message = std::variant<Heartbeat, Timesync, AttitudeQuaternion, LocalPositionNed,
                             LandingTarget, Odometry, CommandLong, CommandAck>;

// The definition (payload length with the extensions, CRC_EXTRA) of the ids above; none else.
std::optional<Definition> definition(uint32_t message_id);

// The message's payload at its full length.
std::vector<uint8_t> payload_of(const Message& m);
uint32_t id_of(const Message& m);

// The message a parsed frame carries (its payload at full length); none for an id not above.
std::optional<Message> message_of(const Frame& f);

// A whole frame of m from (system_id, component_id), appended to out; signed with `key` at
// `timestamp` when a key is given.
void append_message(const Message& m, uint8_t sequence, uint8_t system_id, uint8_t component_id,
                    std::vector<uint8_t>& out, const SigningKey* key = nullptr,
                    uint64_t timestamp = 0);

}  // namespace alight::protocol::mavlink
