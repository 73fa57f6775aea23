#include "drone_app/platform/ardrone2/navboard_protocol.hpp"

#include <algorithm>

namespace alight::drone_app::ardrone2 {
namespace {

uint16_t u16(std::span<const uint8_t, kNavFrameSize> b, size_t at) {
  return static_cast<uint16_t>(b[at] | (b[at + 1] << 8));
}
int16_t i16(std::span<const uint8_t, kNavFrameSize> b, size_t at) { return static_cast<int16_t>(u16(b, at)); }
uint32_t u32(std::span<const uint8_t, kNavFrameSize> b, size_t at) {
  return static_cast<uint32_t>(u16(b, at)) | (static_cast<uint32_t>(u16(b, at + 2)) << 16);
}
void put16(std::array<uint8_t, kNavFrameSize>& b, size_t at, uint16_t v) {
  b[at] = static_cast<uint8_t>(v & 0xff);
  b[at + 1] = static_cast<uint8_t>(v >> 8);
}
void put32(std::array<uint8_t, kNavFrameSize>& b, size_t at, uint32_t v) {
  put16(b, at, static_cast<uint16_t>(v & 0xffff));
  put16(b, at + 2, static_cast<uint16_t>(v >> 16));
}

constexpr size_t kChecksumAt = 0x3a;

}  // namespace

uint16_t nav_checksum(std::span<const uint8_t, kNavFrameSize> bytes) {
  uint32_t sum = 0;
  for (size_t at = 2; at < kChecksumAt; at += 2) sum += u16(bytes, at);
  return static_cast<uint16_t>(sum & 0xffff);
}

std::optional<NavFrame> decode_nav_frame(std::span<const uint8_t, kNavFrameSize> b) {
  if (u16(b, 0) != kNavSizeWord) return std::nullopt;
  NavFrame f;
  f.checksum = u16(b, kChecksumAt);
  if (f.checksum != nav_checksum(b)) return std::nullopt;
  f.seq = u16(b, 0x02);
  for (size_t i = 0; i < 3; ++i) {
    f.acc[i] = u16(b, 0x04 + 2 * i);
    f.gyro[i] = i16(b, 0x0a + 2 * i);
    f.mag[i] = i16(b, 0x34 + 2 * i);
  }
  f.acc_temp = u16(b, 0x10);
  f.gyro_temp = u16(b, 0x12);
  f.us_echo = u16(b, 0x14);
  f.us_echo_start = u16(b, 0x16);
  f.us_echo_end = u16(b, 0x18);
  f.us_association_echo = u16(b, 0x1a);
  f.us_distance_echo = u16(b, 0x1c);
  f.us_curve_time = u16(b, 0x1e);
  f.us_curve_value = u16(b, 0x20);
  f.us_curve_ref = u16(b, 0x22);
  f.nb_echo = u16(b, 0x24);
  f.sum_echo = u32(b, 0x26);
  f.gradient = i16(b, 0x2a);
  f.flag_echo_ini = u16(b, 0x2c);
  f.pressure = static_cast<int32_t>(u32(b, 0x2e));
  f.pressure_temp = u16(b, 0x32);
  return f;
}

std::array<uint8_t, kNavFrameSize> encode_nav_frame(const NavFrame& f) {
  std::array<uint8_t, kNavFrameSize> b{};
  put16(b, 0x00, kNavSizeWord);
  put16(b, 0x02, f.seq);
  for (size_t i = 0; i < 3; ++i) {
    put16(b, 0x04 + 2 * i, f.acc[i]);
    put16(b, 0x0a + 2 * i, static_cast<uint16_t>(f.gyro[i]));
    put16(b, 0x34 + 2 * i, static_cast<uint16_t>(f.mag[i]));
  }
  put16(b, 0x10, f.acc_temp);
  put16(b, 0x12, f.gyro_temp);
  put16(b, 0x14, f.us_echo);
  put16(b, 0x16, f.us_echo_start);
  put16(b, 0x18, f.us_echo_end);
  put16(b, 0x1a, f.us_association_echo);
  put16(b, 0x1c, f.us_distance_echo);
  put16(b, 0x1e, f.us_curve_time);
  put16(b, 0x20, f.us_curve_value);
  put16(b, 0x22, f.us_curve_ref);
  put16(b, 0x24, f.nb_echo);
  put32(b, 0x26, f.sum_echo);
  put16(b, 0x2a, static_cast<uint16_t>(f.gradient));
  put16(b, 0x2c, f.flag_echo_ini);
  put32(b, 0x2e, static_cast<uint32_t>(f.pressure));
  put16(b, 0x32, f.pressure_temp);
  put16(b, kChecksumAt, nav_checksum(b));
  return b;
}

std::optional<double> sonar_height_m(uint16_t us_echo) {
  if ((us_echo & 0x8000) == 0) return std::nullopt;
  return (us_echo & 0x7fff) * 0.034 / 100.0;
}

void NavStream::feed(std::span<const uint8_t> bytes, std::vector<NavFrame>& out) {
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
  size_t at = 0;
  while (buf_.size() - at >= kNavFrameSize) {
    if (buf_[at] != (kNavSizeWord & 0xff) || buf_[at + 1] != (kNavSizeWord >> 8)) {
      ++at;
      ++stats_.bytes_skipped;
      continue;
    }
    const std::span<const uint8_t, kNavFrameSize> window(buf_.data() + at, kNavFrameSize);
    if (const auto f = decode_nav_frame(window)) {
      out.push_back(*f);
      ++stats_.frames;
      at += kNavFrameSize;
    } else {
      ++stats_.checksum_errors;
      ++stats_.bytes_skipped;
      ++at;
    }
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(at));
}

}  // namespace alight::drone_app::ardrone2
