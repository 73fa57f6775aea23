#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

// MAVLink 2 framing, as the protocol's specification gives it: the start byte 0xFD, the
// payload's length, the incompatibility and compatibility flags, a sequence number, the sender's
// system and component ids, a 24-bit message id, the payload with its trailing zero bytes cut
// (at least one byte kept), and a CRC-16/MCRF4XX of everything after the start byte, then of the
// message's CRC_EXTRA byte (which the message's definition fixes). A signed frame (incompatibility
// flag 0x01) carries 13 bytes more; their check is not done here.
namespace alight::protocol::mavlink {

inline constexpr uint8_t kStx = 0xFD;
inline constexpr size_t kHeaderBytes = 10;  // the start byte to the message id
inline constexpr size_t kSignatureBytes = 13;
inline constexpr uint8_t kIncompatSigned = 0x01;

// The CRC-16/MCRF4XX (MAVLink's "X.25") of the bytes, continued from crc.
uint16_t crc_x25(std::span<const uint8_t> bytes, uint16_t crc = 0xFFFF);

struct Frame {
  uint8_t sequence = 0;
  uint8_t system_id = 0;
  uint8_t component_id = 0;
  uint32_t message_id = 0;
  uint8_t incompat_flags = 0;
  // The payload at its full length: the bytes the sender cut are zeros again.
  std::vector<uint8_t> payload;
};

// One frame of the message whose payload (at its full length) is given, appended to out.
void append_frame(uint32_t message_id, uint8_t crc_extra, std::span<const uint8_t> payload,
                  uint8_t sequence, uint8_t system_id, uint8_t component_id,
                  std::vector<uint8_t>& out);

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
};

// Frames out of a byte stream (a UDP datagram's or a serial line's bytes, in pieces of any
// size). Whatever is not a whole frame of a known message with its CRC right is counted and
// skipped, never handed on, and searched past from its start byte's next.
class Parser {
 public:
  using Definitions = std::function<std::optional<Definition>(uint32_t message_id)>;
  explicit Parser(Definitions definitions) : definitions_(std::move(definitions)) {}

  void feed(std::span<const uint8_t> bytes, const std::function<void(const Frame&)>& on_frame);
  const ParserStats& stats() const { return stats_; }

 private:
  // Takes whole frames from the front of buf_; false when more bytes are needed.
  bool take_one(const std::function<void(const Frame&)>& on_frame);

  Definitions definitions_;
  std::vector<uint8_t> buf_;
  ParserStats stats_;
};

}  // namespace alight::protocol::mavlink
