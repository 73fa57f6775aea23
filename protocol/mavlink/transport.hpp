#pragma once

#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <system_error>
#include <vector>

#include "protocol/mavlink/output_address.hpp"

namespace alight::protocol::mavlink {

// The bytes of a MAVLink link to and from an autopilot, on the io_context's thread.
// Nothing is ever waited for: bytes that cannot go now (nobody listening, a radio unplugged,
// a line slower than the answers) are counted and dropped, since a landing target a moment old
// is worth nothing later.
class MavlinkTransport {
 public:
  using OnBytes = std::function<void(std::span<const uint8_t>)>;
  virtual ~MavlinkTransport() = default;
  // Opens it and reads from it until close(), each chunk to on_bytes. An error where it
  // cannot open.
  virtual std::error_code open(OnBytes on_bytes) = 0;
  virtual void close() = 0;
  virtual void send(std::vector<uint8_t> bytes) = 0;
  // Sends that did not go out (whole messages).
  virtual uint64_t failures() const = 0;
};

// UDP: to one address from a port of its own; whatever comes back to that port, from
// anywhere, is read (listening: on that address, to whoever sent last). A serial device: 8N1 at its
// baud rate, no flow control; what waits for the line is kept to a tenth of a second of it (the
// oldest dropped first), and a device that fails (a USB radio pulled out) is closed and opened
// again every second until it is back.
std::unique_ptr<MavlinkTransport> make_transport(boost::asio::io_context& io,
                                                 const OutputAddress& to);

}  // namespace alight::protocol::mavlink
