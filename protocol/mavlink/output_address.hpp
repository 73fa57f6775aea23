#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>

namespace alight::protocol::mavlink {

// Where the station's MAVLink goes, written as MAVSDK and QGroundControl users write it:
// udp://HOST:PORT (a numeric host: the autopilot's MAVLink UDP port, or a router's) or
// serial:///dev/DEVICE:BAUD (a telemetry radio or the autopilot's own port, 8N1, no flow
// control).
struct UdpAddress {
  std::string host;
  uint16_t port = 0;
  // The vehicle's side (the simulator's autopilot): bound to host:port, it answers whoever
  // sent to it last. Never parsed from text.
  bool listen = false;
  bool operator==(const UdpAddress&) const = default;
};
struct SerialAddress {
  std::string device;  // an absolute path
  unsigned baud = 0;   // one of kSerialBauds
  bool operator==(const SerialAddress&) const = default;
};
using OutputAddress = std::variant<UdpAddress, SerialAddress>;

// The rates a serial port is opened at: those telemetry radios and autopilots use, which
// termios names.
inline constexpr unsigned kSerialBauds[] = {9600,   19200,  38400,  57600,
                                            115200, 230400, 460800, 921600};

// None where the text is neither form.
std::optional<OutputAddress> parse_output(const std::string& url);

}  // namespace alight::protocol::mavlink
