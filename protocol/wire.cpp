#include "protocol/wire.hpp"

#include <algorithm>

namespace alight::protocol {

void ByteWriter::str(const std::string& s, size_t max_len) {
  const size_t n = std::min({s.size(), max_len, size_t{255}});
  u8(static_cast<uint8_t>(n));
  out_.insert(out_.end(), s.begin(), s.begin() + static_cast<std::ptrdiff_t>(n));
}

uint64_t ByteReader::get(int n) {
  if (!ok() || remaining() < static_cast<size_t>(n)) {
    fail(Errc::kTruncated);
    return 0;
  }
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(in_[pos_ + i]) << (8 * i);
  pos_ += static_cast<size_t>(n);
  return v;
}

bool ByteReader::boolean() {
  const uint8_t v = u8();
  if (v > 1) fail(Errc::kBadField);
  return v == 1;
}

std::string ByteReader::str(size_t max_len) {
  const size_t n = u8();
  if (n > max_len) fail(Errc::kBadField);
  const auto b = bytes(n);
  return ok() ? std::string(b.begin(), b.end()) : std::string();
}

std::span<const uint8_t> ByteReader::bytes(size_t n) {
  if (!ok() || remaining() < n) {
    fail(Errc::kTruncated);
    return {};
  }
  const auto out = in_.subspan(pos_, n);
  pos_ += n;
  return out;
}

}  // namespace alight::protocol
