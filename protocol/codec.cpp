#include "protocol/codec.hpp"

#include <cmath>

#include "protocol/errors.hpp"
#include "protocol/wire.hpp"

namespace alight::protocol {

namespace {

constexpr size_t kIdLen = 64;
constexpr size_t kPhaseNameLen = 32;
constexpr size_t kReasonLen = 160;
constexpr uint16_t kMaxImageSide = 4096;

template <int N>
void put(ByteWriter& w, const Eigen::Matrix<double, N, 1>& v) {
  for (int i = 0; i < N; ++i) w.f64(v[i]);
}

template <int N>
void get(ByteReader& r, Eigen::Matrix<double, N, 1>& v) {
  for (int i = 0; i < N; ++i) v[i] = r.f64();
}

template <int N>
bool finite(const Eigen::Matrix<double, N, 1>& v) {
  return v.allFinite();
}

// Payload layouts. Each writer and its reader list the same fields in the same order.

void write(ByteWriter& w, const Hello& m) {
  w.u8(static_cast<uint8_t>(m.role));
  w.u8(m.protocol_version);
  w.str(m.drone_id, kIdLen);
  w.str(m.camera_model_id, kIdLen);
  w.str(m.software, kIdLen);
  w.bytes(m.session_nonce);
}

Errc read(ByteReader& r, Hello& m) {
  const uint8_t role = r.u8();
  m.protocol_version = r.u8();
  m.drone_id = r.str(kIdLen);
  m.camera_model_id = r.str(kIdLen);
  m.software = r.str(kIdLen);
  const auto nonce = r.bytes(m.session_nonce.size());
  if (!r.ok()) return r.error();
  std::copy(nonce.begin(), nonce.end(), m.session_nonce.begin());
  if (role < 1 || role > 3) return Errc::kBadField;
  m.role = static_cast<Role>(role);
  return {};
}

void write(ByteWriter& w, const Heartbeat& m) {
  w.i64(m.send_time_ns);
  w.i64(m.echo_time_ns);
  w.i64(m.echo_hold_ns);
}

Errc read(ByteReader& r, Heartbeat& m) {
  m.send_time_ns = r.i64();
  m.echo_time_ns = r.i64();
  m.echo_hold_ns = r.i64();
  if (!r.ok()) return r.error();
  if (m.echo_hold_ns < 0) return Errc::kBadField;
  return {};
}

void write(ByteWriter& w, const ImageFrame& m) {
  w.i64(m.capture_time_ns);
  w.u32(m.frame_seq);
  w.u16(m.width);
  w.u16(m.height);
  w.u8(static_cast<uint8_t>(m.format));
  w.boolean(m.pose_valid);
  w.boolean(m.altitude_valid);
  put<3>(w, m.p_world_body);
  w.f64(m.q_world_body.w());
  w.f64(m.q_world_body.x());
  w.f64(m.q_world_body.y());
  w.f64(m.q_world_body.z());
  put<3>(w, m.v_world_body);
  w.f64(m.altitude_m);
  w.u32(static_cast<uint32_t>(m.pixels.size()));
  w.bytes(m.pixels);
  w.boolean(m.target_pose_valid);
  put<3>(w, m.p_world_target);
  w.f64(m.q_world_target.w());
  w.f64(m.q_world_target.x());
  w.f64(m.q_world_target.y());
  w.f64(m.q_world_target.z());
}

Errc read(ByteReader& r, ImageFrame& m, uint8_t version) {
  m.capture_time_ns = r.i64();
  m.frame_seq = r.u32();
  m.width = r.u16();
  m.height = r.u16();
  const uint8_t format = r.u8();
  m.pose_valid = r.boolean();
  m.altitude_valid = r.boolean();
  get<3>(r, m.p_world_body);
  const double qw = r.f64(), qx = r.f64(), qy = r.f64(), qz = r.f64();
  get<3>(r, m.v_world_body);
  m.altitude_m = r.f64();
  const uint32_t n = r.u32();
  // The pixel count is checked against what is left before anything is allocated.
  if (!r.ok() || n > r.remaining()) return Errc::kTruncated;
  const auto px = r.bytes(n);
  if (!r.ok()) return r.error();
  if (version >= 2) {
    m.target_pose_valid = r.boolean();
    get<3>(r, m.p_world_target);
    const double tw = r.f64(), tx = r.f64(), ty = r.f64(), tz = r.f64();
    if (!r.ok()) return r.error();
    m.q_world_target = Eigen::Quaterniond(tw, tx, ty, tz);
    if (!finite<3>(m.p_world_target) || !m.q_world_target.coeffs().allFinite())
      return Errc::kNonFinite;
    if (m.target_pose_valid && std::abs(m.q_world_target.norm() - 1.0) > 1e-4)
      return Errc::kBadQuaternion;
  }
  m.q_world_body = Eigen::Quaterniond(qw, qx, qy, qz);
  if (!finite<3>(m.p_world_body) || !finite<3>(m.v_world_body) ||
      !m.q_world_body.coeffs().allFinite() || !std::isfinite(m.altitude_m)) {
    return Errc::kNonFinite;
  }
  if (m.pose_valid && std::abs(m.q_world_body.norm() - 1.0) > 1e-4) return Errc::kBadQuaternion;
  if (format < 1 || format > 3) return Errc::kBadField;
  m.format = static_cast<PixelFormat>(format);
  if (m.width == 0 || m.height == 0 || m.width > kMaxImageSide || m.height > kMaxImageSide) {
    return Errc::kBadImage;
  }
  const size_t area = size_t{m.width} * m.height;
  switch (m.format) {
    case PixelFormat::kGray8:
      if (n != area) return Errc::kBadImage;
      break;
    case PixelFormat::kUyvy:
      if (n != 2 * area || m.width % 2 != 0) return Errc::kBadImage;
      break;
    case PixelFormat::kJpeg:
      if (n < 4) return Errc::kBadImage;
      break;
  }
  m.pixels.assign(px.begin(), px.end());
  return {};
}

void write(ByteWriter& w, const TargetState& m) {
  w.i64(m.capture_time_ns);
  w.u32(m.frame_seq);
  w.boolean(m.detected);
  w.boolean(m.filter_valid);
  w.u8(static_cast<uint8_t>(m.marker_used));
  w.u16(m.marker_id);
  put<4>(w, m.measured);
  put<8>(w, m.filtered);
  put<8>(w, m.predicted);
  w.u8(m.prediction_steps);
  w.f64(m.prediction_horizon_s);
  put<8>(w, m.covariance_diag);
  w.i64(m.decode_ns);
  w.i64(m.detect_ns);
  w.i64(m.pose_ns);
  w.i64(m.filter_ns);
  w.i64(m.total_ns);
}

Errc read(ByteReader& r, TargetState& m) {
  m.capture_time_ns = r.i64();
  m.frame_seq = r.u32();
  m.detected = r.boolean();
  m.filter_valid = r.boolean();
  const uint8_t used = r.u8();
  m.marker_id = r.u16();
  get<4>(r, m.measured);
  get<8>(r, m.filtered);
  get<8>(r, m.predicted);
  m.prediction_steps = r.u8();
  m.prediction_horizon_s = r.f64();
  get<8>(r, m.covariance_diag);
  m.decode_ns = r.i64();
  m.detect_ns = r.i64();
  m.pose_ns = r.i64();
  m.filter_ns = r.i64();
  m.total_ns = r.i64();
  if (!r.ok()) return r.error();
  if (used > 3) return Errc::kBadField;
  m.marker_used = static_cast<MarkerUsed>(used);
  if (!finite<4>(m.measured) || !finite<8>(m.filtered) || !finite<8>(m.predicted) ||
      !finite<8>(m.covariance_diag) || !std::isfinite(m.prediction_horizon_s)) {
    return Errc::kNonFinite;
  }
  return {};
}

void write(ByteWriter& w, const Telemetry& m) {
  w.i64(m.time_ns);
  w.u8(m.mission_phase);
  w.str(m.phase_name, kPhaseNameLen);
  w.str(m.last_transition, kReasonLen);
  w.f32(m.loop_rate_hz);
  w.f32(m.loop_jitter_p50_us);
  w.f32(m.loop_jitter_p99_us);
  w.f32(m.loop_jitter_max_us);
  w.u32(m.loop_overruns);
  w.f32(m.battery_v);
  w.f32(m.battery_fraction);
  w.f32(m.link_rtt_ms);
}

Errc read(ByteReader& r, Telemetry& m) {
  m.time_ns = r.i64();
  m.mission_phase = r.u8();
  m.phase_name = r.str(kPhaseNameLen);
  m.last_transition = r.str(kReasonLen);
  m.loop_rate_hz = r.f32();
  m.loop_jitter_p50_us = r.f32();
  m.loop_jitter_p99_us = r.f32();
  m.loop_jitter_max_us = r.f32();
  m.loop_overruns = r.u32();
  m.battery_v = r.f32();
  m.battery_fraction = r.f32();
  m.link_rtt_ms = r.f32();
  if (!r.ok()) return r.error();
  for (float f : {m.loop_rate_hz, m.loop_jitter_p50_us, m.loop_jitter_p99_us, m.loop_jitter_max_us,
                  m.battery_v, m.battery_fraction, m.link_rtt_ms}) {
    if (!std::isfinite(f)) return Errc::kNonFinite;
  }
  return {};
}

bool valid_command_kind(uint8_t k) { return k >= 1 && k <= 4; }

void write(ByteWriter& w, const Command& m) {
  w.u32(m.command_id);
  w.u8(static_cast<uint8_t>(m.kind));
  w.str(m.drone_id, kIdLen);
}

Errc read(ByteReader& r, Command& m) {
  m.command_id = r.u32();
  const uint8_t kind = r.u8();
  m.drone_id = r.str(kIdLen);
  if (!r.ok()) return r.error();
  if (!valid_command_kind(kind)) return Errc::kBadField;
  m.kind = static_cast<CommandKind>(kind);
  return {};
}

void write(ByteWriter& w, const CommandAck& m) {
  w.u32(m.command_id);
  w.u8(static_cast<uint8_t>(m.kind));
  w.boolean(m.accepted);
  w.str(m.reason, kReasonLen);
}

Errc read(ByteReader& r, CommandAck& m) {
  m.command_id = r.u32();
  const uint8_t kind = r.u8();
  m.accepted = r.boolean();
  m.reason = r.str(kReasonLen);
  if (!r.ok()) return r.error();
  if (!valid_command_kind(kind)) return Errc::kBadField;
  m.kind = static_cast<CommandKind>(kind);
  return {};
}

template <class T>
std::error_code decode_as(std::span<const uint8_t> payload, Message& out) {
  ByteReader r(payload);
  T m;
  if (const Errc e = read(r, m); e != Errc{}) return e;
  if (r.remaining() != 0) return Errc::kTrailingBytes;
  out = std::move(m);
  return {};
}

}  // namespace

void encode_payload(const Message& m, std::vector<uint8_t>& out) {
  ByteWriter w(out);
  std::visit([&w](const auto& v) { write(w, v); }, m);
}

std::error_code decode_payload(MessageType type, std::span<const uint8_t> payload, Message& out,
                               uint8_t version) {
  switch (type) {
    case MessageType::kHello: return decode_as<Hello>(payload, out);
    case MessageType::kHeartbeat: return decode_as<Heartbeat>(payload, out);
    case MessageType::kImageFrame: {
      ByteReader r(payload);
      ImageFrame m;
      if (const Errc e = read(r, m, version); e != Errc{}) return e;
      if (r.remaining() != 0) return Errc::kTrailingBytes;
      out = std::move(m);
      return {};
    }
    case MessageType::kTargetState: return decode_as<TargetState>(payload, out);
    case MessageType::kTelemetry: return decode_as<Telemetry>(payload, out);
    case MessageType::kCommand: return decode_as<Command>(payload, out);
    case MessageType::kCommandAck: return decode_as<CommandAck>(payload, out);
  }
  return Errc::kUnknownType;
}

void encode_frame(const Message& m, uint32_t sequence, std::vector<uint8_t>& out) {
  // The payload is written in place after a header-sized gap, to avoid a copy of the pixels.
  const size_t start = out.size();
  out.resize(start + kHeaderSize);
  encode_payload(m, out);
  const auto payload_len = static_cast<uint32_t>(out.size() - start - kHeaderSize);
  write_header(out.data() + start, static_cast<uint8_t>(type_of(m)), 0, payload_len, sequence);
  append_crc(out, start);
}

std::vector<uint8_t> encode_frame(const Message& m, uint32_t sequence) {
  std::vector<uint8_t> out;
  encode_frame(m, sequence, out);
  return out;
}

std::error_code decode_message(const FrameView& frame, Message& out) {
  return decode_payload(static_cast<MessageType>(frame.header.type), frame.payload, out,
                        frame.header.version);
}

}  // namespace alight::protocol
