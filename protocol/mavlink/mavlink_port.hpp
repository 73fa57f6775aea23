#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <memory>
#include <string>
#include <system_error>

#include "common/clock.hpp"
#include "protocol/mavlink/landing_target_link.hpp"
#include "protocol/mavlink/transport.hpp"

namespace alight::protocol::mavlink {

// LandingTargetLink on a transport (UDP or a serial device), on the io_context's thread: a
// LANDING_TARGET for each answer, what comes back read as the autopilot's side, and a
// HEARTBEAT and a TIMESYNC request once a second.
class MavlinkPort {
 public:
  MavlinkPort(boost::asio::io_context& io, LinkConfig config, const common::Clock& steady);
  // An error where the address cannot be opened.
  std::error_code start(const OutputAddress& to);
  void stop();
  // Set before start(): see LandingTargetLink::listen.
  void listen(LandingTargetLink::Listener listener) { link_.listen(std::move(listener)); }
  void send_message(const Message& m);
  void send_answer(const protocol::TargetState& answer, const std::optional<DronePose>& drone,
                   const Eigen::Vector3d& t_body_cam, int64_t capture_steady_ns);

  const LandingTargetLink& link() const { return link_; }
  // For a status line: "MAVLink 12 targets sent, autopilot heard, 3 TIMESYNC answered".
  std::string status() const;
  uint64_t send_failures() const { return transport_ ? transport_->failures() : 0; }

 private:
  Instant now() const;
  void send(std::vector<uint8_t> bytes);
  void tick();

  boost::asio::io_context& io_;
  LandingTargetLink link_;
  const common::Clock& steady_;
  std::unique_ptr<MavlinkTransport> transport_;
  boost::asio::steady_timer timer_;
  bool running_ = false;
};

}  // namespace alight::protocol::mavlink
