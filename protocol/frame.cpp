#include "protocol/frame.hpp"

#include <algorithm>
#include <boost/crc.hpp>
#include <cstring>

#include "protocol/errors.hpp"
#include "protocol/wire.hpp"

namespace alight::protocol {

namespace {
using Crc16CcittFalse = boost::crc_optimal<16, 0x1021, 0xFFFF, 0, false, false>;
}  // namespace

uint16_t header_check(std::span<const uint8_t> bytes) {
  Crc16CcittFalse crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

void write_header(uint8_t* h, uint8_t type, uint8_t flags, uint32_t payload_length, uint32_t sequence) {
  h[0] = kMagic0;
  h[1] = kMagic1;
  h[2] = kProtocolVersion;
  h[3] = type;
  h[4] = flags;
  h[5] = 0;
  store_u32(h + 6, payload_length);
  store_u32(h + 10, sequence);
  store_u16(h + 14, header_check({h, 14}));
}

void append_crc(std::vector<uint8_t>& out, size_t frame_start) {
  const uint32_t crc = crc32c({out.data() + frame_start, out.size() - frame_start});
  out.resize(out.size() + kCrcSize);
  store_u32(out.data() + out.size() - kCrcSize, crc);
}

void append_frame(uint8_t type, uint32_t sequence, std::span<const uint8_t> payload,
                  std::vector<uint8_t>& out, uint8_t flags, std::span<const uint8_t> trailer) {
  const size_t start = out.size();
  out.resize(start + kHeaderSize);
  write_header(out.data() + start, type, flags, static_cast<uint32_t>(payload.size()), sequence);
  out.insert(out.end(), payload.begin(), payload.end());
  out.insert(out.end(), trailer.begin(), trailer.end());
  append_crc(out, start);
}

namespace {
// What a decoder holds before any frame asks for more: every message but an image fits.
constexpr size_t kInitialBuffer = 16 * 1024;
}  // namespace

FrameDecoder::FrameDecoder(uint32_t max_payload)
    : max_payload_(std::min(max_payload, kMaxPayload)),
      buf_(std::min(kInitialBuffer, kHeaderSize + max_payload_ + kAuthTrailerSize + kCrcSize)) {}

DecodeResult FrameDecoder::feed(std::span<const uint8_t> input) {
  if (begin_ > 0 && !input.empty()) {
    // Move the partial frame to the front so a whole maximum-size frame always fits.
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  const size_t n = std::min(input.size(), buf_.size() - end_);
  if (n > 0) std::memcpy(buf_.data() + end_, input.data(), n);
  end_ += n;
  DecodeResult r = parse();
  r.consumed = n;
  return r;
}

DecodeResult FrameDecoder::finish() {
  DecodeResult r = parse();
  if (r.status != DecodeStatus::kNeedMore || buffered() == 0) return r;
  ++stats_.truncated;
  return invalid(Errc::kTruncatedFrame, 1);
}

DecodeResult FrameDecoder::invalid(Errc e, size_t skipped) {
  begin_ += skipped;
  DecodeResult r;
  r.status = DecodeStatus::kInvalid;
  r.error = make_error_code(e);
  r.skipped = skipped;
  return r;
}

DecodeResult FrameDecoder::parse() {
  // Find the next magic. A lone kMagic0 at the very end may be the start of one, so it stays.
  size_t pos = begin_;
  while (pos < end_) {
    if (buf_[pos] == kMagic0 && (pos + 1 == end_ || buf_[pos + 1] == kMagic1)) break;
    ++pos;
  }
  if (pos > begin_) {
    stats_.garbage_bytes += pos - begin_;
    return invalid(Errc::kGarbage, pos - begin_);
  }
  if (end_ - begin_ < kHeaderSize) return {};

  const uint8_t* h = buf_.data() + begin_;
  if (load_u16(h + 14) != header_check({h, 14})) {
    ++stats_.bad_header;
    return invalid(Errc::kBadHeaderCheck, 1);
  }
  FrameHeader header;
  header.version = h[2];
  header.type = h[3];
  header.flags = h[4];
  header.payload_length = load_u32(h + 6);
  header.sequence = load_u32(h + 10);
  if (header.version != kProtocolVersion) {
    ++stats_.bad_version;
    return invalid(Errc::kUnsupportedVersion, 1);
  }
  if ((header.flags & ~kFlagAuthTrailer) != 0 || h[5] != 0) {
    ++stats_.bad_flags;
    return invalid(Errc::kBadFlags, 1);
  }
  if (header.payload_length > max_payload_) {
    ++stats_.oversize;
    return invalid(Errc::kOversize, 1);
  }
  const size_t trailer = (header.flags & kFlagAuthTrailer) ? kAuthTrailerSize : 0;
  const size_t total = kHeaderSize + header.payload_length + trailer + kCrcSize;
  if (end_ - begin_ < total) {
    // Grown to what a checked header announces, never further than the maximum frame: a
    // connection that never sends a large frame never costs one.
    if (total > buf_.size()) {
      if (begin_ > 0) {
        std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
        end_ -= begin_;
        begin_ = 0;
      }
      buf_.resize(total);
    }
    return {};
  }

  if (load_u32(h + total - kCrcSize) != crc32c({h, total - kCrcSize})) {
    ++stats_.bad_crc;
    return invalid(Errc::kBadCrc, 1);
  }
  frame_.header = header;
  frame_.payload = {h + kHeaderSize, header.payload_length};
  frame_.trailer = {h + kHeaderSize + header.payload_length, trailer};
  begin_ += total;
  ++stats_.frames;
  DecodeResult r;
  r.status = DecodeStatus::kComplete;
  return r;
}

}  // namespace alight::protocol
