#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "protocol/vrpn/errors.hpp"

// VRPN's wire format (vrpn 07.xx), as the real server and clients put it on the wire; see
// tests/data/vrpn/ for captured sessions. All integers and doubles are big-endian.
//  - Each side first sends a 24-byte cookie: "vrpn: ver. 07.38", two spaces, the log-mode
//    digit, NUL padding.
//  - Then messages: a 24-byte header of six 32-bit words (length = 24 + unpadded payload
//    length, time sec, time usec, sender id, type id, sequence), then the payload padded to a
//    multiple of 8 bytes. Padding bytes are not always zero.
//  - Sender and type ids are each side's own numbers, named by description messages (type -1
//    for senders, -2 for types) that may come at any time.
namespace alight::protocol::vrpn {

inline constexpr size_t kCookieSize = 24;
inline constexpr size_t kHeaderSize = 24;
// The real library's TCP buffer is 64000 bytes and a tracker message is under 100, so
// anything longer is not a message we can use, and is refused before it is buffered.
inline constexpr uint32_t kMaxLength = 64000;
inline constexpr uint16_t kDefaultPort = 3883;

inline constexpr int32_t kSenderDescription = -1;
inline constexpr int32_t kTypeDescription = -2;
inline constexpr int32_t kUdpDescription = -3;

inline constexpr std::string_view kControlSender = "VRPN Control";
inline constexpr std::string_view kPosQuatType = "vrpn_Tracker Pos_Quat";
inline constexpr std::string_view kVelocityType = "vrpn_Tracker Velocity";
inline constexpr std::string_view kPingType = "vrpn_Base ping_message";
inline constexpr std::string_view kPongType = "vrpn_Base pong_message";

inline size_t padded(size_t n) { return (n + 7) & ~size_t{7}; }

std::array<uint8_t, kCookieSize> make_cookie();
// Checks a peer's cookie: "vrpn: ver. 07.xx" is accepted whatever xx is.
std::error_code check_cookie(std::span<const uint8_t> cookie);

struct Header {
  uint32_t length = 0;  // kHeaderSize + payload length (unpadded)
  uint32_t sec = 0;
  uint32_t usec = 0;
  int32_t sender = 0;
  int32_t type = 0;
  uint32_t seq = 0;
  size_t payload_size() const { return length - kHeaderSize; }
  size_t wire_size() const { return kHeaderSize + padded(payload_size()); }
  double time_s() const { return sec + usec * 1e-6; }
};

Header read_header(std::span<const uint8_t> bytes);  // bytes.size() >= kHeaderSize
std::error_code check_length(uint32_t length);

// Appends one message (header, payload, zero padding).
void append_message(std::vector<uint8_t>& out, uint32_t sec, uint32_t usec, int32_t sender, int32_t type,
                    uint32_t seq, std::span<const uint8_t> payload);

// Sender and type descriptions: u32 n = strlen(name) + 1, then the name and its NUL.
std::vector<uint8_t> description_payload(std::string_view name);
std::optional<std::string> parse_description(std::span<const uint8_t> payload);
// UDP_DESCRIPTION: the sender field is the port, the payload the address, NUL-terminated.
std::vector<uint8_t> udp_description_payload(std::string_view address);
std::optional<std::string> parse_udp_description(std::span<const uint8_t> payload);

// A tracker report. Pos_Quat: vec is the position (m), q the orientation. Velocity: vec is the
// velocity (m/s), q the rotation over dt seconds. The wire order of the quaternion is x, y, z, w.
struct TrackerPayload {
  int32_t sensor = 0;
  Eigen::Vector3d vec = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  double dt = 0;
};
std::optional<TrackerPayload> parse_pos_quat(std::span<const uint8_t> payload);   // 64 bytes
std::optional<TrackerPayload> parse_velocity(std::span<const uint8_t> payload);   // 72 bytes
std::vector<uint8_t> pos_quat_payload(const TrackerPayload& p);
std::vector<uint8_t> velocity_payload(const TrackerPayload& p);

// Incremental decoder of one TCP direction: the cookie, then messages. Unlike alight's own
// frames, VRPN has no magic to resynchronise on, so an invalid length ends the stream.
class StreamDecoder {
 public:
  enum class Status { kNeedMore, kCookie, kMessage, kInvalid };
  struct Result {
    Status status = Status::kNeedMore;
    size_t consumed = 0;
    std::error_code error;
  };

  Result feed(std::span<const uint8_t> input);
  // Valid after kMessage until the next feed().
  const Header& header() const { return header_; }
  std::span<const uint8_t> payload() const { return payload_; }

 private:
  std::vector<uint8_t> buf_ = std::vector<uint8_t>(kHeaderSize + padded(kMaxLength - kHeaderSize));
  size_t begin_ = 0;
  size_t end_ = 0;
  bool cookie_done_ = false;
  std::error_code failed_;
  Header header_;
  std::span<const uint8_t> payload_;
};

// Walks the messages of one UDP datagram (whole messages, no cookie) and calls f(header,
// payload) for each; returns an error if a length is invalid or the datagram ends early.
template <class F>
std::error_code for_each_message(std::span<const uint8_t> datagram, F&& f) {
  while (!datagram.empty()) {
    if (datagram.size() < kHeaderSize) return Errc::kTruncatedDatagram;
    const Header h = read_header(datagram);
    if (const auto ec = check_length(h.length)) return ec;
    if (datagram.size() < kHeaderSize + h.payload_size()) return Errc::kTruncatedDatagram;
    f(h, datagram.subspan(kHeaderSize, h.payload_size()));
    datagram = datagram.subspan(std::min(datagram.size(), h.wire_size()));
  }
  return {};
}

}  // namespace alight::protocol::vrpn

