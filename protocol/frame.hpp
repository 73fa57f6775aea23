#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <system_error>
#include <vector>

#include "protocol/crc32c.hpp"
#include "protocol/errors.hpp"
#include "protocol/messages.hpp"

// The one frame format of the link and of the log files:
//
//   offset size  field
//   0      2     magic 0xA1 0x16
//   2      1     protocol version
//   3      1     message type
//   4      1     flags (bit 0: an authentication trailer follows the payload; others reserved 0)
//   5      1     reserved, 0
//   6      4     payload length (u32, little-endian), at most the decoder's maximum
//   10     4     sequence number (u32, per sender and direction)
//   14     2     header check: CRC-16/CCITT-FALSE of bytes 0..13
//   16     n     payload
//   16+n   t     authentication trailer (t = kAuthTrailerSize when flag bit 0 is set, else 0)
//   16+n+t 4     CRC-32C (Castagnoli) of every byte before it
//
// The header check lets a reader reject a false frame start after 16 bytes instead of waiting
// for a bogus length's worth of data, which is what keeps resynchronisation after garbage fast.
namespace alight::protocol {

inline constexpr uint8_t kMagic0 = 0xA1;
inline constexpr uint8_t kMagic1 = 0x16;
inline constexpr size_t kHeaderSize = 16;
inline constexpr size_t kCrcSize = 4;
inline constexpr uint8_t kFlagAuthTrailer = 0x01;
inline constexpr size_t kAuthTrailerSize = 24;  // reserved for pre-shared-key signing
// Large enough for a 1280x720 UYVY image; everything else is far smaller.
inline constexpr uint32_t kMaxPayload = 2u * 1024u * 1024u;

struct FrameHeader {
  uint8_t version = kProtocolVersion;
  uint8_t type = 0;
  uint8_t flags = 0;
  uint32_t payload_length = 0;
  uint32_t sequence = 0;
};

// A decoded frame; its spans point into the decoder's buffer and stay valid until the next
// call to feed().
struct FrameView {
  FrameHeader header;
  std::span<const uint8_t> payload;
  std::span<const uint8_t> trailer;  // empty unless flag bit 0 is set
};

uint16_t header_check(std::span<const uint8_t> first_14_bytes);

// Writes the 16 header bytes (check word included) at h.
void write_header(uint8_t* h, uint8_t type, uint8_t flags, uint32_t payload_length, uint32_t sequence);
// Appends the CRC-32C of out[frame_start..] to out.
void append_crc(std::vector<uint8_t>& out, size_t frame_start);

// Appends one whole frame around `payload` to `out`.
void append_frame(uint8_t type, uint32_t sequence, std::span<const uint8_t> payload,
                  std::vector<uint8_t>& out, uint8_t flags = 0,
                  std::span<const uint8_t> trailer = {});

enum class DecodeStatus { kNeedMore, kComplete, kInvalid };

struct DecodeResult {
  DecodeStatus status = DecodeStatus::kNeedMore;
  size_t consumed = 0;    // bytes taken from the input given to feed()
  std::error_code error;  // with kInvalid: why (Errc)
  size_t skipped = 0;     // with kInvalid: bytes dropped (garbage run, or 1 for a false start)
};

struct DecoderStats {
  uint64_t frames = 0;
  uint64_t garbage_bytes = 0;
  uint64_t bad_header = 0;
  uint64_t bad_version = 0;
  uint64_t bad_flags = 0;
  uint64_t oversize = 0;
  uint64_t bad_crc = 0;
  uint64_t truncated = 0;
  // The decoder's work, for the tests that bound it: bytes run through the CRC-32C and bytes
  // moved inside the buffer.
  uint64_t crc_bytes = 0;
  uint64_t moved_bytes = 0;
};

// Incremental frame decoder: fed arbitrary chunks, it answers complete,
// need-more or invalid. After an invalid frame start it drops one byte and looks for the next
// magic, so a later good frame is never lost.
//
// Its work is linear in its input, however the input was crafted. A false start whose header
// check passes (a crafted stream can have one every 16 bytes, each announcing 2 MiB) costs a
// bounded amount: the CRC of a candidate frame comes from CRCs of the buffer's prefixes, kept at
// every 64th byte and each computed once (crc32c_combine), not from a pass over the frame; and
// bytes are moved to the front of the buffer only once at least half of it has been read.
//
// Its buffer starts small and grows, by doubling, to twice the largest frame a checked header
// announces (so that the rule above holds), never to more than twice the largest frame it
// accepts. The memory is allocated unfilled: pages that no byte arrived in are never touched,
// so a connection that never sends a large frame never costs one.
//
// Use:
//   while (true) {
//     auto r = decoder.feed(input);
//     input = input.subspan(r.consumed);
//     if (r.status == DecodeStatus::kComplete) handle(decoder.frame());
//     else if (r.status == DecodeStatus::kInvalid) report(r.error);
//     else if (input.empty()) break;  // kNeedMore: wait for more bytes
//   }
//   // and at the end of a file: for (r = decoder.finish(); r.status != kNeedMore; ...)
class FrameDecoder {
 public:
  // Frames of protocol versions from oldest_version to kProtocolVersion are taken (a log's
  // reader reads older logs); the link takes its own version only.
  explicit FrameDecoder(uint32_t max_payload = kMaxPayload,
                        uint8_t oldest_version = kProtocolVersion);

  // A frame already buffered is answered without taking input (consumed 0); input is taken
  // only when more is needed.
  DecodeResult feed(std::span<const uint8_t> input);
  // The input has ended (end of a log file): a partial frame can never complete, so it is
  // reported as kTruncatedFrame and the bytes after its first are searched for whole frames
  // (a log appended to after a crash has good records after a cut one). Call until kNeedMore.
  DecodeResult finish();
  const FrameView& frame() const { return frame_; }
  const DecoderStats& stats() const { return stats_; }
  size_t buffered() const { return end_ - begin_; }
  size_t capacity() const { return capacity_; }
  // The most the buffer grows to.
  size_t max_capacity() const;
  // Forgets any partial frame (after a reconnect, say).
  void reset();

 private:
  DecodeResult parse();
  DecodeResult invalid(Errc e, size_t skipped);
  // Makes room behind begin_ for a frame of `total` bytes, growing or compacting.
  void make_room(size_t total);
  void move_to(std::unique_ptr<uint8_t[]> to, size_t capacity);
  // The CRC-32C of buf_[0, pos), from the nearest checkpoint below pos.
  uint32_t prefix_crc(size_t pos);

  uint32_t max_payload_;
  uint8_t oldest_version_;
  std::unique_ptr<uint8_t[]> buf_;
  size_t capacity_ = 0;
  size_t begin_ = 0;
  size_t end_ = 0;
  std::vector<uint32_t> prefix_;  // prefix_[i]: the CRC of buf_[0, i * 64)
  FrameView frame_;
  DecoderStats stats_;
};

}  // namespace alight::protocol
