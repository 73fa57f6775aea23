#include "protocol/mavlink/mavlink_port.hpp"

#include <chrono>

namespace alight::protocol::mavlink {

MavlinkPort::MavlinkPort(boost::asio::io_context& io, LinkConfig config,
                         const common::Clock& steady)
    : io_(io), link_(std::move(config)), steady_(steady), timer_(io) {}

std::error_code MavlinkPort::start(const OutputAddress& to) {
  transport_ = make_transport(io_, to);
  if (const auto ec = transport_->open(
          [this](std::span<const uint8_t> bytes) { send(link_.receive(bytes, now())); }))
    return ec;
  running_ = true;
  tick();
  return {};
}

void MavlinkPort::stop() {
  running_ = false;
  timer_.cancel();
  if (transport_) transport_->close();
}

Instant MavlinkPort::now() const {
  return Instant{steady_.now().count(), std::chrono::duration_cast<std::chrono::nanoseconds>(
                                            std::chrono::system_clock::now().time_since_epoch())
                                            .count()};
}

void MavlinkPort::send(std::vector<uint8_t> bytes) {
  if (running_) transport_->send(std::move(bytes));
}

void MavlinkPort::send_message(const Message& m) { send(link_.message(m, now())); }

void MavlinkPort::send_answer(const protocol::TargetState& answer,
                              const std::optional<DronePose>& drone,
                              const Eigen::Vector3d& t_body_cam, int64_t capture_steady_ns) {
  send(link_.answer(answer, drone, t_body_cam, capture_steady_ns, now()));
}

std::string MavlinkPort::status() const {
  const auto& s = link_.stats();
  const uint64_t failed = send_failures();
  return "MAVLink " + std::to_string(s.landing_targets) + " targets sent" +
         (failed ? " (" + std::to_string(failed) + " messages could not go out)" : "") +
         ", autopilot " + (s.heartbeats_heard ? "heard" : "not heard") + ", " +
         std::to_string(s.timesync_answered) + " TIMESYNC answered";
}

void MavlinkPort::tick() {
  if (!running_) return;
  const auto t = now();
  send(link_.heartbeat(t));
  send(link_.timesync_request(t));
  timer_.expires_after(std::chrono::seconds(1));
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) tick();
  });
}

}  // namespace alight::protocol::mavlink
