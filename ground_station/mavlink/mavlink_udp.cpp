#include "ground_station/mavlink/mavlink_udp.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/ip/address.hpp>
#include <chrono>

namespace alight::ground_station::mavlink_out {

namespace asio = boost::asio;
using asio::ip::udp;

MavlinkUdp::MavlinkUdp(asio::io_context& io, LinkConfig config, const common::Clock& steady)
    : io_(io), link_(std::move(config)), steady_(steady), socket_(io), timer_(io) {}

std::error_code MavlinkUdp::start(const std::string& host, uint16_t port) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(host, ec);
  if (ec) return ec;
  to_ = udp::endpoint(address, port);
  socket_.open(to_.protocol(), ec);
  if (!ec) socket_.bind(udp::endpoint(to_.protocol(), 0), ec);
  if (ec) return ec;
  running_ = true;
  receive_more();
  tick();
  return {};
}

void MavlinkUdp::stop() {
  running_ = false;
  timer_.cancel();
  boost::system::error_code ec;
  socket_.close(ec);
}

Instant MavlinkUdp::now() const {
  return Instant{steady_.now().count(), std::chrono::duration_cast<std::chrono::nanoseconds>(
                                            std::chrono::system_clock::now().time_since_epoch())
                                            .count()};
}

void MavlinkUdp::send(const std::vector<uint8_t>& bytes) {
  if (bytes.empty() || !running_) return;
  boost::system::error_code ec;
  socket_.send_to(asio::buffer(bytes), to_, 0, ec);
  if (ec) ++send_failures_;
}

void MavlinkUdp::send_answer(const protocol::TargetState& answer,
                             const std::optional<DronePose>& drone,
                             const Eigen::Vector3d& t_body_cam, int64_t capture_steady_ns) {
  send(link_.answer(answer, drone, t_body_cam, capture_steady_ns, now()));
}

void MavlinkUdp::receive_more() {
  socket_.async_receive_from(
      asio::buffer(buf_), from_, [this](const boost::system::error_code& ec, size_t n) {
        if (!running_ || ec == asio::error::operation_aborted) return;
        // An ICMP "port unreachable" of an earlier send reads as an error here: the next read
        // goes on.
        if (!ec) send(link_.receive(std::span<const uint8_t>(buf_.data(), n), now()));
        receive_more();
      });
}

void MavlinkUdp::tick() {
  if (!running_) return;
  const auto t = now();
  send(link_.heartbeat(t));
  send(link_.timesync_request(t));
  timer_.expires_after(std::chrono::seconds(1));
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) tick();
  });
}

}  // namespace alight::ground_station::mavlink_out
