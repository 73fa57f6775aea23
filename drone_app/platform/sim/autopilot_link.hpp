#pragma once

#include <Eigen/Core>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <system_error>
#include <vector>

#include "common/clock.hpp"
#include "protocol/mavlink/frame.hpp"
#include "protocol/mavlink/timesync.hpp"
#include "protocol/mavlink/transport.hpp"

namespace alight::drone_app::sim_platform {

// The MAVLink side of the simulator's stand-in PX4 vehicle, as PX4's receiver takes a
// LANDING_TARGET (src/modules/mavlink/mavlink_receiver.cpp): only position_valid = 1 in
// MAV_FRAME_LOCAL_NED, its x, y, z the target's position in the local frame; another frame is
// refused and counted. It answers TIMESYNC requests and sends its own heartbeat, as an
// autopilot does. Pure: the caller moves the bytes.
class AutopilotMavlink {
 public:
  explicit AutopilotMavlink(uint8_t system_id = 1, uint8_t component_id = 1);

  // Bytes from the station: what to send back (answers to TIMESYNC requests).
  std::vector<uint8_t> receive(std::span<const uint8_t> bytes, int64_t now_ns);
  std::vector<uint8_t> heartbeat();
  // Each LANDING_TARGET in arrival order, not yet handed on: the target's position where it
  // was taken, none where it was refused (so that each still pairs with its answer).
  std::deque<std::optional<Eigen::Vector3d>>& targets() { return targets_; }

  uint64_t taken() const { return taken_; }
  uint64_t refused() const { return refused_; }  // a frame other than LOCAL_NED, or no position
  const protocol::mavlink::ParserStats& parser_stats() const { return parser_.stats(); }

 private:
  uint8_t system_id_, component_id_;
  protocol::mavlink::Parser parser_;
  protocol::mavlink::TimesyncExchange timesync_;
  std::deque<std::optional<Eigen::Vector3d>> targets_;
  uint8_t sequence_ = 0;
  uint64_t taken_ = 0, refused_ = 0;
};

// AutopilotMavlink on a UDP port of the loopback, on the io_context's thread: it answers to
// whoever last sent to it, and sends its heartbeat there once a second.
class AutopilotUdp {
 public:
  AutopilotUdp(boost::asio::io_context& io, const common::Clock& clock);
  std::error_code start(uint16_t port);
  void stop();
  AutopilotMavlink& mavlink() { return mavlink_; }

 private:
  void tick();

  boost::asio::io_context& io_;
  AutopilotMavlink mavlink_;
  const common::Clock& clock_;
  std::unique_ptr<protocol::mavlink::MavlinkTransport> transport_;
  boost::asio::steady_timer timer_;
  bool heard_ = false, running_ = false;
};

}  // namespace alight::drone_app::sim_platform
