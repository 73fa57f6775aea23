#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <tuple>
#include <vector>

// MAVLink 2 framing, as the protocol's specification gives it: the start byte 0xFD, the
// payload's length, the incompatibility and compatibility flags, a sequence number, the sender's
// system and component ids, a 24-bit message id, the payload with its trailing zero bytes cut
// (at least one byte kept), and a CRC-16/MCRF4XX of everything after the start byte, then of the
// message's CRC_EXTRA byte (which the message's definition fixes). A signed frame (incompatibility
// flag 0x01) carries 13 bytes more: the link id, a 48-bit timestamp (10 us since 2015-01-01 UTC,
// increasing on each link) and the first 6 bytes of SHA-256 over the 32-byte secret key, the
// frame from its start byte to its CRC, the link id and the timestamp.
namespace alight::protocol::mavlink {

inline constexpr uint8_t kStx = 0xFD;
inline constexpr size_t kHeaderBytes = 10;  // the start byte to the message id
inline constexpr size_t kSignatureBytes = 13;
inline constexpr uint8_t kIncompatSigned = 0x01;

// The CRC-16/MCRF4XX (MAVLink's "X.25") of the bytes, continued from crc.
uint16_t crc_x25(std::span<const uint8_t> bytes, uint16_t crc = 0xFFFF);

// A signing key shared with the autopilot, and the link id this side signs with.
struct SigningKey {
  std::array<uint8_t, 32> secret{};
  uint8_t link_id = 0;
};

// The signing timestamp of a Unix time (ns): 10 us units since 2015-01-01 00:00 UTC.
uint64_t signing_timestamp(int64_t unix_ns);

struct Frame {
  uint8_t sequence = 0;
  uint8_t system_id = 0;
  uint8_t component_id = 0;
  uint32_t message_id = 0;
  uint8_t incompat_flags = 0;
  bool signature_checked = false;  // signed, and its signature right for the parser's key
  // The payload at its full length: the bytes the sender cut are zeros again.
  std::vector<uint8_t> payload;
};

// One frame of the message whose payload (at its full length) is given, appended to out; signed
// with `key` at `timestamp` (signing_timestamp) when a key is given.
void append_frame(uint32_t message_id, uint8_t crc_extra, std::span<const uint8_t> payload,
                  uint8_t sequence, uint8_t system_id, uint8_t component_id,
                  std::vector<uint8_t>& out, const SigningKey* key = nullptr,
                  uint64_t timestamp = 0);

// What a message id's definition fixes: its payload's full length and its CRC_EXTRA.
struct Definition {
  uint8_t length = 0;
  uint8_t crc_extra = 0;
};

struct ParserStats {
  uint64_t frames = 0;         // whole frames of known messages, their CRC right
  uint64_t garbage_bytes = 0;  // bytes that begin no frame (MAVLink 1's among them)
  uint64_t bad_crc = 0;        // a known message whose CRC is wrong, or a false start
  uint64_t unknown =
      0;  // a start with a message id or flags unknown here: its CRC cannot be checked
  uint64_t too_long = 0;  // a payload longer than its definition's
  // With a key: frames refused for want of a signature, for a wrong one, or for a timestamp
  // not past the last one of their link (a replay).
  uint64_t not_signed = 0, bad_signature = 0, replayed = 0;
};

// Frames out of a byte stream (a UDP datagram's or a serial line's bytes, in pieces of any
// size). Whatever is not a whole frame of a known message with its CRC right is counted and
// skipped, never handed on, and searched past from its start byte's next.
class Parser {
 public:
  using Definitions = std::function<std::optional<Definition>(uint32_t message_id)>;
  // With a key, only frames signed with it are handed on, each link's timestamps increasing;
  // without one, signed frames are taken as they are (the specification's rule for a system
  // that does not sign).
  explicit Parser(Definitions definitions, std::optional<SigningKey> key = std::nullopt)
      : definitions_(std::move(definitions)), key_(key) {}

  void feed(std::span<const uint8_t> bytes, const std::function<void(const Frame&)>& on_frame);
  const ParserStats& stats() const { return stats_; }

 private:
  // Takes whole frames from the front of buf_; false when more bytes are needed.
  bool take_one(const std::function<void(const Frame&)>& on_frame);

  Definitions definitions_;
  std::optional<SigningKey> key_;
  std::map<std::tuple<uint8_t, uint8_t, uint8_t>, uint64_t>
      last_timestamp_;  // by system, component, link
  std::vector<uint8_t> buf_;
  ParserStats stats_;
};

}  // namespace alight::protocol::mavlink
