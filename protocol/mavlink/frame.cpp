#include "protocol/mavlink/frame.hpp"

#include <sodium.h>

#include <algorithm>

namespace alight::protocol::mavlink {

uint16_t crc_x25(std::span<const uint8_t> bytes, uint16_t crc) {
  for (const uint8_t b : bytes) {
    uint8_t t = static_cast<uint8_t>(b ^ (crc & 0xff));
    t = static_cast<uint8_t>(t ^ (t << 4));
    crc = static_cast<uint16_t>((crc >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4));
  }
  return crc;
}

namespace {

// The 6 bytes of the signature of a frame (start byte to CRC), its link id and timestamp.
std::array<uint8_t, 6> signature_of(const SigningKey& key, std::span<const uint8_t> frame,
                                    std::span<const uint8_t> link_and_time) {
  crypto_hash_sha256_state s;
  crypto_hash_sha256_init(&s);
  crypto_hash_sha256_update(&s, key.secret.data(), key.secret.size());
  crypto_hash_sha256_update(&s, frame.data(), frame.size());
  crypto_hash_sha256_update(&s, link_and_time.data(), link_and_time.size());
  std::array<uint8_t, crypto_hash_sha256_BYTES> digest{};
  crypto_hash_sha256_final(&s, digest.data());
  std::array<uint8_t, 6> out{};
  std::copy_n(digest.begin(), out.size(), out.begin());
  return out;
}

// Seconds from the Unix epoch to 2015-01-01 00:00 UTC.
constexpr int64_t kSigningEpochS = 1'420'070'400;

}  // namespace

uint64_t signing_timestamp(int64_t unix_ns) {
  return static_cast<uint64_t>(
      std::max<int64_t>(0, (unix_ns - kSigningEpochS * 1'000'000'000) / 10'000));
}

void append_frame(uint32_t message_id, uint8_t crc_extra, std::span<const uint8_t> payload,
                  uint8_t sequence, uint8_t system_id, uint8_t component_id,
                  std::vector<uint8_t>& out, const SigningKey* key, uint64_t timestamp) {
  size_t length = payload.size();
  while (length > 1 && payload[length - 1] == 0) --length;
  const size_t start = out.size();
  out.insert(out.end(),
             {kStx, static_cast<uint8_t>(length), key ? kIncompatSigned : uint8_t{0}, 0, sequence,
              system_id, component_id, static_cast<uint8_t>(message_id),
              static_cast<uint8_t>(message_id >> 8), static_cast<uint8_t>(message_id >> 16)});
  out.insert(out.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(length));
  uint16_t crc = crc_x25(std::span<const uint8_t>(out).subspan(start + 1));
  crc = crc_x25(std::span<const uint8_t>(&crc_extra, 1), crc);
  out.push_back(static_cast<uint8_t>(crc));
  out.push_back(static_cast<uint8_t>(crc >> 8));
  if (!key) return;
  std::array<uint8_t, 7> link_and_time{key->link_id};
  for (int i = 0; i < 6; ++i)
    link_and_time[static_cast<size_t>(1 + i)] = static_cast<uint8_t>(timestamp >> (8 * i));
  const auto signature =
      signature_of(*key, std::span<const uint8_t>(out).subspan(start), link_and_time);
  out.insert(out.end(), link_and_time.begin(), link_and_time.end());
  out.insert(out.end(), signature.begin(), signature.end());
}

void Parser::feed(std::span<const uint8_t> bytes,
                  const std::function<void(const Frame&)>& on_frame) {
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
  while (take_one(on_frame)) {
  }
}

bool Parser::take_one(const std::function<void(const Frame&)>& on_frame) {
  // To the next start byte.
  const auto stx = std::find(buf_.begin(), buf_.end(), kStx);
  stats_.garbage_bytes += static_cast<uint64_t>(stx - buf_.begin());
  buf_.erase(buf_.begin(), stx);
  if (buf_.size() < kHeaderBytes) return false;
  const size_t length = buf_[1];
  const bool is_signed = (buf_[2] & kIncompatSigned) != 0;
  const size_t whole = kHeaderBytes + length + 2 + (is_signed ? kSignatureBytes : 0);
  const uint32_t id = buf_[7] | (uint32_t{buf_[8]} << 8) | (uint32_t{buf_[9]} << 16);
  const auto definition = definitions_(id);
  // Flags this side does not know make a frame unreadable (the specification's rule). A frame
  // of a message without a definition here (another component's) cannot have its CRC checked,
  // so it may as well be a false start in other bytes: only its start byte is skipped, and the
  // search goes on from the next, which never skips a frame of ours.
  if (!definition || (buf_[2] & ~kIncompatSigned) != 0) {
    ++stats_.unknown;
    buf_.erase(buf_.begin());
    return true;
  }
  // Longer than the message can be: a false start.
  if (length > definition->length) {
    ++stats_.too_long;
    buf_.erase(buf_.begin());
    return true;
  }
  if (buf_.size() < whole) return false;
  uint16_t crc = crc_x25(std::span<const uint8_t>(buf_).subspan(1, kHeaderBytes - 1 + length));
  crc = crc_x25(std::span<const uint8_t>(&definition->crc_extra, 1), crc);
  const uint16_t sent =
      static_cast<uint16_t>(buf_[kHeaderBytes + length] | (buf_[kHeaderBytes + length + 1] << 8));
  if (crc != sent) {
    ++stats_.bad_crc;
    buf_.erase(buf_.begin());
    return true;
  }
  Frame f;
  if (key_) {
    if (!is_signed) {
      ++stats_.not_signed;
      buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(whole));
      return true;
    }
    const size_t at = kHeaderBytes + length + 2;
    const std::span<const uint8_t> bytes(buf_);
    const auto expected = signature_of(*key_, bytes.first(at), bytes.subspan(at, 7));
    if (!std::equal(expected.begin(), expected.end(),
                    buf_.begin() + static_cast<std::ptrdiff_t>(at + 7))) {
      ++stats_.bad_signature;
      buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(whole));
      return true;
    }
    uint64_t timestamp = 0;
    for (int i = 5; i >= 0; --i)
      timestamp = (timestamp << 8) | buf_[at + 1 + static_cast<size_t>(i)];
    auto& last = last_timestamp_[{buf_[5], buf_[6], buf_[at]}];
    if (timestamp <= last) {
      ++stats_.replayed;
      buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(whole));
      return true;
    }
    last = timestamp;
    f.signature_checked = true;
  }
  f.incompat_flags = buf_[2];
  f.sequence = buf_[4];
  f.system_id = buf_[5];
  f.component_id = buf_[6];
  f.message_id = id;
  f.payload.assign(buf_.begin() + kHeaderBytes,
                   buf_.begin() + static_cast<std::ptrdiff_t>(kHeaderBytes + length));
  f.payload.resize(definition->length, 0);
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(whole));
  ++stats_.frames;
  on_frame(f);
  return true;
}

}  // namespace alight::protocol::mavlink
