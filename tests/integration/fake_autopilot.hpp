#pragma once

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <utility>
#include <vector>

#include "common/clock.hpp"
#include "protocol/mavlink/frame.hpp"
#include "protocol/mavlink/messages.hpp"

namespace alight::testing {

// PX4 as a companion computer or a ground station hears it on a MAVLink link over UDP: the pose of
// its flight (pose_at its boot time) as ATTITUDE_QUATERNION and LOCAL_POSITION_NED at 50 Hz,
// TIMESYNC answered on its boot clock, and every LANDING_TARGET kept. Or an autopilot that
// streams them only once asked (MAV_CMD_SET_MESSAGE_INTERVAL), as ArduPilot does
// ATTITUDE_QUATERNION, or that refuses. It sends to whoever sent to it last.
struct FakeAutopilot {
  using PoseAt = std::function<std::pair<Eigen::Vector3d, Eigen::Quaterniond>(int64_t boot_ns)>;
  common::SteadyClock& clock;
  PoseAt pose_at;
  int64_t boot0_ns;  // our clock's time at the autopilot's boot
  boost::asio::io_context io;
  boost::asio::ip::udp::socket socket{
      io, boost::asio::ip::udp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0)};
  std::mutex mu;
  std::optional<boost::asio::ip::udp::endpoint> peer;
  std::vector<protocol::mavlink::LandingTarget> targets;
  std::vector<protocol::mavlink::CommandLong> commands;
  int heartbeats = 0;
  std::optional<uint8_t> answer_requests;  // the MAV_RESULT it answers them with; none: ignored
  std::atomic<bool> streaming{true}, running{true};
  std::thread thread;
  uint8_t sequence = 0;
  int64_t last_stream_ns = 0;

  FakeAutopilot(common::SteadyClock& c, PoseAt pose)
      : clock(c), pose_at(std::move(pose)), boot0_ns(c.now().count() - 3'000'000'000) {
    socket.non_blocking(true);
    thread = std::thread([this] { loop(); });
  }
  ~FakeAutopilot() {
    running = false;
    thread.join();
  }
  uint16_t port() const { return socket.local_endpoint().port(); }
  void send(const protocol::mavlink::Message& m, const boost::asio::ip::udp::endpoint& to) {
    std::vector<uint8_t> bytes;
    protocol::mavlink::append_message(m, sequence++, 1, 1, bytes);
    boost::system::error_code ec;
    socket.send_to(boost::asio::buffer(bytes), to, 0, ec);
  }
  void loop() {
    protocol::mavlink::Parser parser(protocol::mavlink::definition);
    std::array<uint8_t, 2048> buf;
    while (running) {
      for (;;) {
        boost::asio::ip::udp::endpoint from;
        boost::system::error_code ec;
        const size_t n = socket.receive_from(boost::asio::buffer(buf), from, 0, ec);
        if (ec) break;
        std::lock_guard l(mu);
        peer = from;
        parser.feed(std::span(buf.data(), n), [&](const protocol::mavlink::Frame& f) {
          const auto m = protocol::mavlink::message_of(f);
          if (!m) return;
          if (const auto* t = std::get_if<protocol::mavlink::LandingTarget>(&*m))
            targets.push_back(*t);
          if (std::holds_alternative<protocol::mavlink::Heartbeat>(*m)) ++heartbeats;
          if (const auto* c = std::get_if<protocol::mavlink::CommandLong>(&*m)) {
            commands.push_back(*c);
            if (answer_requests) {
              send(protocol::mavlink::CommandAck{c->command, *answer_requests, 0, 0, f.system_id,
                                                 f.component_id},
                   from);
              if (*answer_requests == 0) streaming = true;
            }
          }
          if (const auto* ts = std::get_if<protocol::mavlink::Timesync>(&*m); ts && ts->tc1 == 0)
            send(protocol::mavlink::Timesync{clock.now().count() - boot0_ns, ts->ts1, f.system_id,
                                             f.component_id},
                 from);
        });
      }
      std::optional<boost::asio::ip::udp::endpoint> to;
      {
        std::lock_guard l(mu);
        to = peer;
      }
      // A real autopilot answers TIMESYNC at once: read every millisecond, stream every 20.
      const int64_t now = clock.now().count();
      if (to && streaming && now - last_stream_ns >= 20'000'000) {
        last_stream_ns = now;
        const int64_t boot = now - boot0_ns;
        const auto ms = static_cast<uint32_t>(boot / 1'000'000);
        const int64_t at = int64_t{ms} * 1'000'000;
        const auto [p, q] = pose_at(at);
        send(protocol::mavlink::AttitudeQuaternion{ms, static_cast<float>(q.w()),
                                                   static_cast<float>(q.x()),
                                                   static_cast<float>(q.y()),
                                                   static_cast<float>(q.z())},
             *to);
        send(protocol::mavlink::LocalPositionNed{ms, static_cast<float>(p.x()),
                                                 static_cast<float>(p.y()),
                                                 static_cast<float>(p.z()), 2.0f},
             *to);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
};

}  // namespace alight::testing
