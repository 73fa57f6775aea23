#include "protocol/crc32c.hpp"

#include <array>

namespace alight::protocol {

namespace {

constexpr uint32_t kPoly = 0x82F63B78;  // 0x1EDC6F41 bit-reversed

constexpr std::array<std::array<uint32_t, 256>, 8> make_tables() {
  std::array<std::array<uint32_t, 256>, 8> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ kPoly : c >> 1;
    t[0][i] = c;
  }
  for (uint32_t i = 0; i < 256; ++i) {
    for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  }
  return t;
}

constexpr auto kTables = make_tables();

// Polynomials over GF(2) modulo the CRC's, in the reflected order the tables use: the most
// significant bit is x^0. The product of a and b, by shift and add.
uint32_t multiply_mod_p(uint32_t a, uint32_t b) {
  uint32_t product = 0;
  for (uint32_t bit = 1u << 31; bit != 0; bit >>= 1) {
    if (a & bit) product ^= b;
    b = (b & 1) ? (b >> 1) ^ kPoly : b >> 1;  // b times x
  }
  return product;
}

// x^(8 * 2^k) modulo the polynomial, for k = 0..63: a byte of zeros, then squares.
constexpr uint32_t kX0 = 1u << 31;
std::array<uint32_t, 64> make_byte_powers() {
  std::array<uint32_t, 64> t{};
  uint32_t p = kX0;
  for (int i = 0; i < 8; ++i) p = multiply_mod_p(p, kX0 >> 1);  // x^8
  for (auto& e : t) {
    e = p;
    p = multiply_mod_p(p, p);
  }
  return t;
}

}  // namespace

uint32_t crc32c_combine(uint32_t crc_a, uint32_t crc_b, uint64_t length_b) {
  static const auto powers = make_byte_powers();
  // crc(A ‖ B) = crc(A) · x^(8·|B|) + crc(B): the initial and final inversions of A's and B's
  // registers cancel in the sum.
  uint32_t shift = kX0;
  for (int k = 0; length_b != 0; ++k, length_b >>= 1) {
    if (length_b & 1) shift = multiply_mod_p(shift, powers[k]);
  }
  return multiply_mod_p(shift, crc_a) ^ crc_b;
}

uint32_t crc32c(std::span<const uint8_t> bytes, uint32_t crc) {
  uint32_t c = ~crc;
  const uint8_t* p = bytes.data();
  size_t n = bytes.size();
  // Bytes are combined explicitly (not loaded as a word) so the result does not depend on the
  // machine's byte order or alignment rules.
  while (n >= 8) {
    const uint32_t lo = c ^ (uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24);
    c = kTables[7][lo & 0xFF] ^ kTables[6][(lo >> 8) & 0xFF] ^ kTables[5][(lo >> 16) & 0xFF] ^
        kTables[4][lo >> 24] ^ kTables[3][p[4]] ^ kTables[2][p[5]] ^ kTables[1][p[6]] ^ kTables[0][p[7]];
    p += 8;
    n -= 8;
  }
  while (n-- > 0) c = (c >> 8) ^ kTables[0][(c ^ *p++) & 0xFF];
  return ~c;
}

}  // namespace alight::protocol
