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

}  // namespace
}  // namespace alight::protocol
