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

}  // namespace alight::protocol
