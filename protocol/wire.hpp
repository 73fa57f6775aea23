#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "protocol/errors.hpp"

// Little-endian byte writing and bounds-checked reading, the only place that knows the byte
// order of the wire (the AR.Drone 2's ARM and the laptop's x86 are both little-endian, but the
// format must not depend on it).
namespace alight::protocol {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>& out) : out_(out) {}

  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { put(v, 2); }
  void u32(uint32_t v) { put(v, 4); }
  void u64(uint64_t v) { put(v, 8); }
  void i64(int64_t v) { put(static_cast<uint64_t>(v), 8); }
  void f32(float v) { put(std::bit_cast<uint32_t>(v), 4); }
  void f64(double v) { put(std::bit_cast<uint64_t>(v), 8); }
  void boolean(bool v) { u8(v ? 1 : 0); }
  // A string of at most max_len bytes (longer ones are cut), preceded by a u8 length.
  void str(const std::string& s, size_t max_len);
  void bytes(std::span<const uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  size_t size() const { return out_.size(); }

 private:
  void put(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::vector<uint8_t>& out_;
};

// Reads fields in order; after the first failure (too few bytes: kTruncated; a boolean other
// than 0 or 1, or a string longer than its bound: kBadField) every later read fails too, so a
// decoder checks ok() once at the end and returns error().
class ByteReader {
 public:
  explicit ByteReader(std::span<const uint8_t> in) : in_(in) {}

  uint8_t u8() { return static_cast<uint8_t>(get(1)); }
  uint16_t u16() { return static_cast<uint16_t>(get(2)); }
  uint32_t u32() { return static_cast<uint32_t>(get(4)); }
  uint64_t u64() { return get(8); }
  int64_t i64() { return static_cast<int64_t>(get(8)); }
  float f32() { return std::bit_cast<float>(static_cast<uint32_t>(get(4))); }
  double f64() { return std::bit_cast<double>(get(8)); }
  bool boolean();
  std::string str(size_t max_len);
  // A view of the next n bytes (empty and failed when fewer remain).
  std::span<const uint8_t> bytes(size_t n);

  bool ok() const { return error_ == Errc{}; }
  Errc error() const { return error_; }
  size_t remaining() const { return in_.size() - pos_; }

 private:
  uint64_t get(int n);
  std::span<const uint8_t> in_;
  void fail(Errc e) {
    if (ok()) error_ = e;
  }
  size_t pos_ = 0;
  Errc error_{};
};

inline uint16_t load_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
inline uint32_t load_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
inline void store_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void store_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
inline uint64_t load_u64(const uint8_t* p) {
  return static_cast<uint64_t>(load_u32(p)) | (static_cast<uint64_t>(load_u32(p + 4)) << 32);
}
inline void store_u64(uint8_t* p, uint64_t v) {
  store_u32(p, static_cast<uint32_t>(v));
  store_u32(p + 4, static_cast<uint32_t>(v >> 32));
}

}  // namespace alight::protocol
