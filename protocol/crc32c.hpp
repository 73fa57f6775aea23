#pragma once

#include <cstdint>
#include <span>

namespace alight::protocol {

// CRC-32C (Castagnoli; reflected, init and final xor 0xFFFFFFFF), the frame checksum.
// Slicing-by-8: eight bytes per step through eight 256-entry tables. Boost.CRC's
// byte-at-a-time crc_optimal gives the same values (the tests check this) at about 420 MB/s on
// the development machine. That made the CRC over 90% of the cost of framing a 320x240 image,
// on a path the AR.Drone's Cortex-A8 runs at 60 Hz.
uint32_t crc32c(std::span<const uint8_t> bytes, uint32_t crc = 0);

// The CRC-32C of A followed by B from the CRCs of A and of B and the length of B, in time
// logarithmic in that length: crc32c_combine(crc32c(A), crc32c(B), B.size()) == crc32c(A ‖ B).
// It is linear in its CRC arguments, so the CRC of a slice [a, b) of a stream follows from the
// CRCs of the stream's prefixes: crc32c(S[a, b)) == P(b) ^ crc32c_combine(P(a), 0, b - a).
uint32_t crc32c_combine(uint32_t crc_a, uint32_t crc_b, uint64_t length_b);

}  // namespace alight::protocol
