#pragma once

#include <system_error>

namespace alight::protocol {

// Why a frame or a message was rejected (the network layer speaks error_code).
enum class Errc {
  kGarbage = 1,          // bytes skipped while looking for the next frame's magic
  kBadHeaderCheck,       // header check word does not match: not a frame start
  kUnsupportedVersion,   // protocol version other than ours
  kBadFlags,             // unknown flag or reserved bits set
  kOversize,             // payload length above the maximum; refused before any allocation
  kBadCrc,               // CRC-32C over header and payload does not match
  kTruncatedFrame,       // the input ended inside a frame
  kUnknownType,          // message type we do not know
  kTruncated,            // payload shorter than its message needs
  kTrailingBytes,        // payload longer than its message
  kBadField,             // an enum, boolean or string field out of its range
  kNonFinite,            // NaN or infinity in a numeric field
  kBadImage,             // image size, format or pixel count inconsistent
  kBadQuaternion,        // pose quaternion not of unit norm
  kCorruptJpeg,          // JPEG data the decoder refuses
};

const std::error_category& protocol_category();
inline std::error_code make_error_code(Errc e) { return {static_cast<int>(e), protocol_category()}; }

}  // namespace alight::protocol

template <>
struct std::is_error_code_enum<alight::protocol::Errc> : std::true_type {};
