#pragma once

#include <system_error>

namespace alight::protocol::vrpn {

enum class Errc {
  kBadCookie = 1,       // the first 24 bytes are not a VRPN cookie
  kUnsupportedVersion,  // a cookie of another major version than 07
  kLengthTooSmall,      // a length field below the header size
  kLengthTooLarge,      // a length field above kMaxLength
  kBadDescription,      // a sender/type/UDP description whose name is malformed
  kBadPayload,          // a tracker payload too short for its type
  kTruncatedDatagram,   // a UDP datagram ending inside a message
  kNameBeyondBounds,    // a name longer than VRPN's, or one id more than VRPN keeps
  kValueBeyondBounds,   // a report's value not finite, or not of anything in a lab
};
const std::error_category& vrpn_category();
inline std::error_code make_error_code(Errc e) { return {static_cast<int>(e), vrpn_category()}; }

}  // namespace alight::protocol::vrpn

template <>
struct std::is_error_code_enum<alight::protocol::vrpn::Errc> : std::true_type {};
