#include "protocol/mavlink/messages.hpp"

#include "protocol/wire.hpp"

namespace alight::protocol::mavlink {

namespace {

template <size_t N>
void floats(ByteWriter& w, const std::array<float, N>& a) {
  for (const float v : a) w.f32(v);
}
template <size_t N>
void floats(ByteReader& r, std::array<float, N>& a) {
  for (float& v : a) v = r.f32();
}

void write(ByteWriter& w, const Heartbeat& m) {
  w.u32(m.custom_mode);
  w.u8(m.type);
  w.u8(m.autopilot);
  w.u8(m.base_mode);
  w.u8(m.system_status);
  w.u8(m.mavlink_version);
}
void read(ByteReader& r, Heartbeat& m) {
  m.custom_mode = r.u32();
  m.type = r.u8();
  m.autopilot = r.u8();
  m.base_mode = r.u8();
  m.system_status = r.u8();
  m.mavlink_version = r.u8();
}

void write(ByteWriter& w, const Timesync& m) {
  w.i64(m.tc1);
  w.i64(m.ts1);
  w.u8(m.target_system);
  w.u8(m.target_component);
}
void read(ByteReader& r, Timesync& m) {
  m.tc1 = r.i64();
  m.ts1 = r.i64();
  m.target_system = r.u8();
  m.target_component = r.u8();
}

void write(ByteWriter& w, const AttitudeQuaternion& m) {
  w.u32(m.time_boot_ms);
  for (const float v : {m.q1, m.q2, m.q3, m.q4, m.rollspeed, m.pitchspeed, m.yawspeed}) w.f32(v);
  floats(w, m.repr_offset_q);
}
void read(ByteReader& r, AttitudeQuaternion& m) {
  m.time_boot_ms = r.u32();
  for (float* v : {&m.q1, &m.q2, &m.q3, &m.q4, &m.rollspeed, &m.pitchspeed, &m.yawspeed})
    *v = r.f32();
  floats(r, m.repr_offset_q);
}

void write(ByteWriter& w, const LocalPositionNed& m) {
  w.u32(m.time_boot_ms);
  for (const float v : {m.x, m.y, m.z, m.vx, m.vy, m.vz}) w.f32(v);
}
void read(ByteReader& r, LocalPositionNed& m) {
  m.time_boot_ms = r.u32();
  for (float* v : {&m.x, &m.y, &m.z, &m.vx, &m.vy, &m.vz}) *v = r.f32();
}

void write(ByteWriter& w, const LandingTarget& m) {
  w.u64(m.time_usec);
  for (const float v : {m.angle_x, m.angle_y, m.distance, m.size_x, m.size_y}) w.f32(v);
  w.u8(m.target_num);
  w.u8(m.frame);
  for (const float v : {m.x, m.y, m.z}) w.f32(v);
  floats(w, m.q);
  w.u8(m.type);
  w.u8(m.position_valid);
}
void read(ByteReader& r, LandingTarget& m) {
  m.time_usec = r.u64();
  for (float* v : {&m.angle_x, &m.angle_y, &m.distance, &m.size_x, &m.size_y}) *v = r.f32();
  m.target_num = r.u8();
  m.frame = r.u8();
  for (float* v : {&m.x, &m.y, &m.z}) *v = r.f32();
  floats(r, m.q);
  m.type = r.u8();
  m.position_valid = r.u8();
}

void write(ByteWriter& w, const Odometry& m) {
  w.u64(m.time_usec);
  for (const float v : {m.x, m.y, m.z}) w.f32(v);
  floats(w, m.q);
  for (const float v : {m.vx, m.vy, m.vz, m.rollspeed, m.pitchspeed, m.yawspeed}) w.f32(v);
  floats(w, m.pose_covariance);
  floats(w, m.velocity_covariance);
  w.u8(m.frame_id);
  w.u8(m.child_frame_id);
  w.u8(m.reset_counter);
  w.u8(m.estimator_type);
  w.u8(static_cast<uint8_t>(m.quality));
}
void read(ByteReader& r, Odometry& m) {
  m.time_usec = r.u64();
  for (float* v : {&m.x, &m.y, &m.z}) *v = r.f32();
  floats(r, m.q);
  for (float* v : {&m.vx, &m.vy, &m.vz, &m.rollspeed, &m.pitchspeed, &m.yawspeed}) *v = r.f32();
  floats(r, m.pose_covariance);
  floats(r, m.velocity_covariance);
  m.frame_id = r.u8();
  m.child_frame_id = r.u8();
  m.reset_counter = r.u8();
  m.estimator_type = r.u8();
  m.quality = static_cast<int8_t>(r.u8());
}

void write(ByteWriter& w, const CommandLong& m) {
  floats(w, m.param);
  w.u16(m.command);
  w.u8(m.target_system);
  w.u8(m.target_component);
  w.u8(m.confirmation);
}
void read(ByteReader& r, CommandLong& m) {
  floats(r, m.param);
  m.command = r.u16();
  m.target_system = r.u8();
  m.target_component = r.u8();
  m.confirmation = r.u8();
}

// The extension fields follow the two of MAVLink 1 in the definition's order, not by size.
void write(ByteWriter& w, const CommandAck& m) {
  w.u16(m.command);
  w.u8(m.result);
  w.u8(m.progress);
  w.u32(static_cast<uint32_t>(m.result_param2));
  w.u8(m.target_system);
  w.u8(m.target_component);
}
void read(ByteReader& r, CommandAck& m) {
  m.command = r.u16();
  m.result = r.u8();
  m.progress = r.u8();
  m.result_param2 = static_cast<int32_t>(r.u32());
  m.target_system = r.u8();
  m.target_component = r.u8();
}

template <typename T>
std::optional<Message> read_as(std::span<const uint8_t> payload) {
  ByteReader r(payload);
  T m;
  read(r, m);
  if (!r.ok()) return std::nullopt;
  return m;
}

}  // namespace

std::optional<Definition> definition(uint32_t message_id) {
  // Lengths with the extensions, and CRC_EXTRA, as the definitions give them.
  switch (message_id) {
    case Heartbeat::kId:
      return Definition{9, 50};
    case AttitudeQuaternion::kId:
      return Definition{48, 246};
    case LocalPositionNed::kId:
      return Definition{28, 185};
    case Timesync::kId:
      return Definition{18, 34};
    case LandingTarget::kId:
      return Definition{60, 200};
    case Odometry::kId:
      return Definition{233, 91};
    case CommandLong::kId:
      return Definition{33, 152};
    case CommandAck::kId:
      return Definition{10, 143};
    default:
      return std::nullopt;
  }
}

std::vector<uint8_t> payload_of(const Message& m) {
  std::vector<uint8_t> out;
  ByteWriter w(out);
  std::visit([&w](const auto& v) { write(w, v); }, m);
  return out;
}

uint32_t id_of(const Message& m) {
  return std::visit([](const auto& v) { return std::decay_t<decltype(v)>::kId; }, m);
}

std::optional<Message> message_of(const Frame& f) {
  const auto d = definition(f.message_id);
  if (!d || f.payload.size() != d->length) return std::nullopt;
  switch (f.message_id) {
    case Heartbeat::kId:
      return read_as<Heartbeat>(f.payload);
    case Timesync::kId:
      return read_as<Timesync>(f.payload);
    case AttitudeQuaternion::kId:
      return read_as<AttitudeQuaternion>(f.payload);
    case LocalPositionNed::kId:
      return read_as<LocalPositionNed>(f.payload);
    case LandingTarget::kId:
      return read_as<LandingTarget>(f.payload);
    case Odometry::kId:
      return read_as<Odometry>(f.payload);
    case CommandLong::kId:
      return read_as<CommandLong>(f.payload);
    case CommandAck::kId:
      return read_as<CommandAck>(f.payload);
    default:
      return std::nullopt;
  }
}

void append_message(const Message& m, uint8_t sequence, uint8_t system_id, uint8_t component_id,
                    std::vector<uint8_t>& out, const SigningKey* key, uint64_t timestamp) {
  const uint32_t id = id_of(m);
  append_frame(id, definition(id)->crc_extra, payload_of(m), sequence, system_id, component_id, out,
               key, timestamp);
}

}  // namespace alight::protocol::mavlink
