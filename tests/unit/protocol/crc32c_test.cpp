#include <gtest/gtest.h>

#include <boost/crc.hpp>
#include <random>
#include <string_view>

#include "protocol/crc32c.hpp"

namespace alight::protocol {
namespace {

uint32_t reference(std::span<const uint8_t> b) {
  boost::crc_optimal<32, 0x1EDC6F41, 0xFFFFFFFF, 0xFFFFFFFF, true, true> crc;
  crc.process_bytes(b.data(), b.size());
  return crc.checksum();
}

TEST(Crc32c, KnownCheckValue) {
  // The catalogue check value of CRC-32C: crc("123456789") = 0xE3069283.
  constexpr std::string_view s = "123456789";
  EXPECT_EQ(crc32c({reinterpret_cast<const uint8_t*>(s.data()), s.size()}), 0xE3069283u);
  EXPECT_EQ(crc32c({}), 0u);
}

TEST(Crc32c, EqualsBoostCrcOnRandomBuffersAtEveryAlignment) {
  std::mt19937 rng(1);
  std::vector<uint8_t> buf(5000);
  for (auto& b : buf) b = static_cast<uint8_t>(rng());
  for (int i = 0; i < 500; ++i) {
    const size_t off = rng() % 16;
    const size_t len = rng() % (buf.size() - off);
    const std::span<const uint8_t> s(buf.data() + off, len);
    ASSERT_EQ(crc32c(s), reference(s)) << "offset " << off << " length " << len;
  }
}

TEST(Crc32c, CanBeComputedInPieces) {
  std::vector<uint8_t> buf(1000, 0x5a);
  const std::span<const uint8_t> all(buf);
  EXPECT_EQ(crc32c(all.subspan(300), crc32c(all.first(300))), crc32c(all));
}

// Checked against Boost.CRC over the whole, and with the slice identity the frame decoder
// relies on.
TEST(Crc32c, CombinesTheCrcsOfTwoPiecesAndGivesASliceFromTwoPrefixes) {
  std::mt19937 rng(3);
  std::vector<uint8_t> buf(70000);
  for (auto& b : buf) b = static_cast<uint8_t>(rng());
  const std::span<const uint8_t> all(buf);
  for (int i = 0; i < 300; ++i) {
    const size_t a = rng() % buf.size();
    const size_t b = a + rng() % (buf.size() - a + 1);
    const auto head = all.first(a), tail = all.subspan(a, b - a);
    ASSERT_EQ(crc32c_combine(crc32c(head), crc32c(tail), tail.size()), reference(all.first(b))) << a << " " << b;
    ASSERT_EQ(crc32c(all.first(b)) ^ crc32c_combine(crc32c(head), 0, b - a), reference(tail)) << a << " " << b;
  }
  EXPECT_EQ(crc32c_combine(0x12345678, 0x9abcdef0, 0), 0x12345678u ^ 0x9abcdef0u);
}

}  // namespace
}  // namespace alight::protocol
