#pragma once

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <system_error>

#include "common/clock.hpp"
#include "ground_station/mavlink/landing_target_link.hpp"

namespace alight::ground_station::mavlink_out {

// LandingTargetLink over UDP, on the io_context's thread: its frames go to one address (the
// autopilot's MAVLink UDP port, or a router's), and whatever comes back to our port from
// anywhere is read as the autopilot's side. A HEARTBEAT and a TIMESYNC request go once a second.
// A datagram that cannot be sent (nobody listening yet, a network down) is counted and the next
// one tried: an answer a moment old is worth nothing later.
class MavlinkUdp {
 public:
  MavlinkUdp(boost::asio::io_context& io, LinkConfig config, const common::Clock& steady);
  // Opens a socket towards host:port (numeric). An error where it cannot.
  std::error_code start(const std::string& host, uint16_t port);
  void stop();
  void send_answer(const protocol::TargetState& answer, const std::optional<DronePose>& drone,
                   const Eigen::Vector3d& t_body_cam, int64_t capture_steady_ns);

  const LandingTargetLink& link() const { return link_; }
  uint64_t send_failures() const { return send_failures_; }

 private:
  Instant now() const;
  void send(const std::vector<uint8_t>& bytes);
  void receive_more();
  void tick();

  boost::asio::io_context& io_;
  LandingTargetLink link_;
  const common::Clock& steady_;
  boost::asio::ip::udp::socket socket_;
  boost::asio::ip::udp::endpoint to_, from_;
  boost::asio::steady_timer timer_;
  std::array<uint8_t, 2048> buf_{};
  uint64_t send_failures_ = 0;
  bool running_ = false;
};

}  // namespace alight::ground_station::mavlink_out
