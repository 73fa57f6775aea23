#include "drone_app/platform/sim/autopilot_link.hpp"

#include <boost/asio/ip/address.hpp>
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
    : clock_(clock), socket_(io), timer_(io) {}

std::error_code AutopilotUdp::start(uint16_t port) {
  boost::system::error_code ec;
  const asio::ip::udp::endpoint at(asio::ip::make_address("127.0.0.1"), port);
  socket_.open(at.protocol(), ec);
  if (!ec) socket_.bind(at, ec);
  if (ec) return ec;
  running_ = true;
  receive_more();
  tick();
  return {};
}

void AutopilotUdp::stop() {
  running_ = false;
  timer_.cancel();
  boost::system::error_code ec;
  socket_.close(ec);
}

void AutopilotUdp::send(const std::vector<uint8_t>& bytes) {
  if (bytes.empty() || !have_peer_ || !running_) return;
  boost::system::error_code ec;
  socket_.send_to(asio::buffer(bytes), peer_, 0, ec);
}

void AutopilotUdp::receive_more() {
  socket_.async_receive_from(
      asio::buffer(buf_), from_, [this](const boost::system::error_code& ec, size_t n) {
        if (!running_ || ec == asio::error::operation_aborted) return;
        if (!ec) {
          peer_ = from_;
          // Heard at once by a new peer: a lockstep flight can be over before the first tick.
          if (!std::exchange(have_peer_, true)) send(mavlink_.heartbeat());
          send(mavlink_.receive(std::span<const uint8_t>(buf_.data(), n), clock_.now().count()));
        }
        receive_more();
      });
}

void AutopilotUdp::tick() {
  if (!running_) return;
  send(mavlink_.heartbeat());
  timer_.expires_after(std::chrono::seconds(1));
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) tick();
  });
}

}  // namespace alight::drone_app::sim_platform
