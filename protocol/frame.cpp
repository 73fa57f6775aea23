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
constexpr size_t kCheckpointStride = 64;
}  // namespace

FrameDecoder::FrameDecoder(uint32_t max_payload, uint8_t oldest_version)
    : max_payload_(std::min(max_payload, kMaxPayload)), oldest_version_(oldest_version) {
  capacity_ = std::min(kInitialBuffer, max_capacity());
  buf_ = std::make_unique_for_overwrite<uint8_t[]>(capacity_);
}

size_t FrameDecoder::max_capacity() const {
  return 2 * (kHeaderSize + size_t{max_payload_} + kAuthTrailerSize + kCrcSize);
}

void FrameDecoder::reset() {
  begin_ = end_ = 0;
  prefix_.clear();
}

void FrameDecoder::move_to(std::unique_ptr<uint8_t[]> to, size_t capacity) {
  const size_t n = end_ - begin_;
  std::memmove(to ? to.get() : buf_.get(), buf_.get() + begin_, n);
  if (to) {
    buf_ = std::move(to);
    capacity_ = capacity;
  }
  stats_.moved_bytes += n;
  begin_ = 0;
  end_ = n;
  prefix_.clear();  // the checkpoints were of the bytes where they were
}

void FrameDecoder::make_room(size_t total) {
  if (capacity_ < 2 * total) {
    const size_t grown = std::min(max_capacity(), std::max(2 * total, 2 * capacity_));
    move_to(std::make_unique_for_overwrite<uint8_t[]>(grown), grown);
  } else if (begin_ + total > capacity_) {
    // Here begin_ > capacity_ - total >= capacity_ / 2: fewer bytes are moved than were read
    // since the last move.
    move_to(nullptr, capacity_);
  }
}

DecodeResult FrameDecoder::feed(std::span<const uint8_t> input) {
  DecodeResult r = parse();
  if (r.status != DecodeStatus::kNeedMore || input.empty()) return r;
  if (end_ == capacity_) move_to(nullptr, capacity_);  // only a part of a header is left there
  const size_t n = std::min(input.size(), capacity_ - end_);
  std::memcpy(buf_.get() + end_, input.data(), n);
  end_ += n;
  r = parse();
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

uint32_t FrameDecoder::prefix_crc(size_t pos) {
  if (prefix_.empty()) prefix_.push_back(0);
  const size_t k = pos / kCheckpointStride;
  while (prefix_.size() <= k) {
    const size_t from = (prefix_.size() - 1) * kCheckpointStride;
    prefix_.push_back(crc32c({buf_.get() + from, kCheckpointStride}, prefix_.back()));
    stats_.crc_bytes += kCheckpointStride;
  }
  const size_t from = k * kCheckpointStride;
  stats_.crc_bytes += pos - from;
  return crc32c({buf_.get() + from, pos - from}, prefix_[k]);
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

  const uint8_t* h = buf_.get() + begin_;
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
  if (header.version < oldest_version_ || header.version > kProtocolVersion) {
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
    if (begin_ + total > capacity_) make_room(total);
    return {};
  }

  // The frame's CRC from the prefixes' (crc32c_combine): a false start costs the same small
  // amount whatever length it announces.
  const size_t crc_at = begin_ + total - kCrcSize;
  const uint32_t crc = prefix_crc(crc_at) ^ crc32c_combine(prefix_crc(begin_), 0, crc_at - begin_);
  if (load_u32(h + total - kCrcSize) != crc) {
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
