#include "protocol/errors.hpp"

#include <string>

namespace alight::protocol {

namespace {

class Category final : public std::error_category {
 public:
  const char* name() const noexcept override { return "alight.protocol"; }
  std::string message(int c) const override {
    switch (static_cast<Errc>(c)) {
      case Errc::kGarbage: return "garbage bytes skipped before a frame";
      case Errc::kBadHeaderCheck: return "bad header check";
      case Errc::kUnsupportedVersion: return "unsupported protocol version";
      case Errc::kBadFlags: return "unknown flags or reserved bits set";
      case Errc::kOversize: return "payload length above the maximum";
      case Errc::kBadCrc: return "CRC mismatch";
      case Errc::kTruncatedFrame: return "input ended inside a frame";
      case Errc::kUnknownType: return "unknown message type";
      case Errc::kTruncated: return "payload too short for its message";
      case Errc::kTrailingBytes: return "payload longer than its message";
      case Errc::kBadField: return "field out of range";
      case Errc::kNonFinite: return "non-finite number";
      case Errc::kBadImage: return "inconsistent image size or format";
      case Errc::kBadQuaternion: return "quaternion not of unit norm";
      case Errc::kCorruptJpeg: return "corrupt JPEG data";
    }
    return "unknown protocol error " + std::to_string(c);
  }
};

}  // namespace

const std::error_category& protocol_category() {
  static const Category c;
  return c;
}

}  // namespace alight::protocol
