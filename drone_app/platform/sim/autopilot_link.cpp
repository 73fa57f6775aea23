#include "drone_app/platform/sim/autopilot_link.hpp"

#include <chrono>
#include <utility>

#include "protocol/mavlink/messages.hpp"

namespace alight::drone_app::sim_platform {

namespace mav = protocol::mavlink;
namespace asio = boost::asio;

namespace {
constexpr uint8_t kFrameLocalNed = 1;
constexpr uint8_t kTypeQuadrotor = 2;  // MAV_TYPE_QUADROTOR
constexpr uint8_t kAutopilotPx4 = 12;  // MAV_AUTOPILOT_PX4
constexpr uint8_t kStateActive = 4;    // MAV_STATE_ACTIVE
}  // namespace

AutopilotMavlink::AutopilotMavlink(uint8_t system_id, uint8_t component_id)
    : system_id_(system_id),
      component_id_(component_id),
      parser_(mav::definition),
      timesync_(system_id, component_id) {}

std::vector<uint8_t> AutopilotMavlink::receive(std::span<const uint8_t> bytes, int64_t now_ns) {
  std::vector<uint8_t> out;
  parser_.feed(bytes, [&](const mav::Frame& f) {
    const auto m = mav::message_of(f);
    if (!m) return;
    if (const auto* lt = std::get_if<mav::LandingTarget>(&*m)) {
      if (lt->position_valid != 1 || lt->frame != kFrameLocalNed) {
        ++refused_;
        targets_.emplace_back(std::nullopt);
        return;
      }
      targets_.emplace_back(Eigen::Vector3d(lt->x, lt->y, lt->z));
      ++taken_;
    } else if (const auto* ts = std::get_if<mav::Timesync>(&*m)) {
      if (const auto reply = timesync_.receive(*ts, f.system_id, f.component_id, now_ns)) {
        mav::append_message(*reply, sequence_++, system_id_, component_id_, out);
      }
    }
  });
  return out;
}

std::vector<uint8_t> AutopilotMavlink::heartbeat() {
  std::vector<uint8_t> out;
  mav::Heartbeat hb;
  hb.type = kTypeQuadrotor;
  hb.autopilot = kAutopilotPx4;
  hb.system_status = kStateActive;
  mav::append_message(hb, sequence_++, system_id_, component_id_, out);
  return out;
}

AutopilotUdp::AutopilotUdp(asio::io_context& io, const common::Clock& clock)
    : io_(io), clock_(clock), timer_(io) {}

std::error_code AutopilotUdp::start(uint16_t port) {
  transport_ = mav::make_transport(io_, mav::UdpAddress{"127.0.0.1", port, true});
  const auto ec = transport_->open([this](std::span<const uint8_t> bytes) {
    // Heard at once by a new peer: a lockstep flight can be over before the first tick.
    if (!std::exchange(heard_, true)) transport_->send(mavlink_.heartbeat());
    transport_->send(mavlink_.receive(bytes, clock_.now().count()));
  });
  if (ec) return ec;
  running_ = true;
  tick();
  return {};
}

void AutopilotUdp::stop() {
  running_ = false;
  timer_.cancel();
  if (transport_) transport_->close();
}

void AutopilotUdp::tick() {
  if (!running_) return;
  if (heard_) transport_->send(mavlink_.heartbeat());
  timer_.expires_after(std::chrono::seconds(1));
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) tick();
  });
}

}  // namespace alight::drone_app::sim_platform
