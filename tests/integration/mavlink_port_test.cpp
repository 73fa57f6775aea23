// The station's MAVLink port on its two transports: a serial device (a pseudo-terminal standing
// in for a telemetry radio, which can also be pulled out) and UDP, with what goes out read by
// our parser and what comes in answered.
#include "protocol/mavlink/mavlink_port.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio/ip/udp.hpp>
#include <filesystem>
#include <thread>

#include "eventually.hpp"
#include "protocol/mavlink/messages.hpp"

namespace alight::protocol::mavlink {
namespace {

namespace mav = protocol::mavlink;
using alight::testing::eventually;
using mav::OutputAddress;
using mav::SerialAddress;
using mav::UdpAddress;

protocol::TargetState seen_answer(double x) {
  protocol::TargetState a;
  a.detected = true;
  a.filter_valid = true;
  a.predicted.head<3>() = Eigen::Vector3d(x, 0.5, -0.2);
  return a;
}

// Frames read from the other end, by message.
struct Received {
  mav::Parser parser{mav::definition};
  std::vector<mav::Message> messages;
  void feed(std::span<const uint8_t> bytes) {
    parser.feed(bytes, [&](const mav::Frame& f) {
      if (auto m = mav::message_of(f)) messages.push_back(*m);
    });
  }
  template <class T>
  std::vector<T> all() const {
    std::vector<T> out;
    for (const auto& m : messages)
      if (const auto* t = std::get_if<T>(&m)) out.push_back(*t);
    return out;
  }
};

// The port on its own io thread, as the station runs it.
struct Running {
  boost::asio::io_context io;
  common::SteadyClock clock;
  MavlinkPort port{io, LinkConfig{}, clock};
  std::thread thread;
  std::error_code start(const OutputAddress& to) {
    std::error_code ec;
    boost::asio::post(io, [&] { ec = port.start(to); });
    io.run_one();
    if (!ec) thread = std::thread([this] { io.run(); });
    return ec;
  }
  void answer(double x) {
    boost::asio::post(io, [this, x] {
      port.send_answer(seen_answer(x), std::nullopt, Eigen::Vector3d::Zero(), clock.now().count());
    });
  }
  ~Running() {
    boost::asio::post(io, [this] { port.stop(); });
    if (thread.joinable()) thread.join();
  }
};

struct Pty {
  int master = -1, slave = -1;
  std::string path;
  Pty() {
    char name[128] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) == 0) path = name;
    ::fcntl(master, F_SETFL, O_NONBLOCK);
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
  void drain(Received& r) const {
    uint8_t buf[4096];
    for (ssize_t n; (n = ::read(master, buf, sizeof buf)) > 0;)
      r.feed({buf, static_cast<size_t>(n)});
  }
};

TEST(MavlinkPort, OverASerialDeviceTheTargetsGoOutAndTimesyncIsAnswered) {
  Pty pty;
  ASSERT_FALSE(pty.path.empty());
  Running r;
  ASSERT_FALSE(r.start(SerialAddress{pty.path, 57600}));
  // Raw, 8N1, at the rate asked: a MAVLink byte must not be taken for a line ending.
  termios t{};
  ASSERT_EQ(::tcgetattr(pty.slave, &t), 0);
  EXPECT_EQ(::cfgetospeed(&t), B57600);
  EXPECT_FALSE(t.c_lflag & ICANON);
  EXPECT_FALSE(t.c_oflag & OPOST);
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  for (int k = 0; k < 3; ++k) r.answer(1.0 + k);
  Received got;
  ASSERT_TRUE(eventually([&] {
    pty.drain(got);
    return got.all<mav::LandingTarget>().size() == 3 && !got.all<mav::Heartbeat>().empty();
  }));
  EXPECT_FLOAT_EQ(got.all<mav::LandingTarget>()[2].x, 3.0f);
  // The autopilot's TIMESYNC request, with a cut frame before it.
  std::vector<uint8_t> in = {0xfd, 0x20, 0x00};
  mav::append_message(mav::Timesync{0, 4242, 0, 0}, 0, 1, 1, in);
  ASSERT_EQ(::write(pty.master, in.data(), in.size()), static_cast<ssize_t>(in.size()));
  ASSERT_TRUE(eventually([&] {
    pty.drain(got);
    for (const auto& ts : got.all<mav::Timesync>())
      if (ts.ts1 == 4242 && ts.tc1 != 0) return true;
    return false;
  }));
}

// The radio by a stable name, as udev's /dev/serial/by-id/ links give it: pulled out, the name
// leads nowhere; plugged in again, it leads to the new device.
TEST(MavlinkPort, ARadioPulledOutIsCountedAndOpenedAgainWhenItIsBack) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("alight-radio-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto link = dir / "radio";
  auto pty = std::make_unique<Pty>();
  std::filesystem::create_symlink(pty->path, link);
  Running r;
  ASSERT_FALSE(r.start(SerialAddress{link.string(), 115200}));
  r.answer(1.0);
  Received got;
  ASSERT_TRUE(eventually([&] {
    pty->drain(got);
    return got.all<mav::LandingTarget>().size() == 1;
  }));
  // Nobody reads the radio for a while: the terminal fills, a write waits on the line and
  // those behind it are dropped. Then it is pulled out with that write still on its way: its
  // reads and that write fail together.
  std::atomic<uint64_t> failures = 0;
  ASSERT_TRUE(eventually([&] {
    for (int k = 0; k < 20; ++k) r.answer(1.5);
    boost::asio::post(r.io, [&] { failures = r.port.send_failures(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return failures > 0;
  }));
  pty.reset();
  std::filesystem::remove(link);
  failures = 0;
  ASSERT_TRUE(eventually([&] {
    r.answer(2.0);
    boost::asio::post(r.io, [&] { failures = r.port.send_failures(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return failures > 0;
  }));
  pty = std::make_unique<Pty>();
  std::filesystem::create_symlink(pty->path, link);
  Received again;
  ASSERT_TRUE(eventually(
      [&] {
        r.answer(3.0);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        pty->drain(again);
        return !again.all<mav::LandingTarget>().empty();
      },
      std::chrono::milliseconds(10000)));
  EXPECT_FLOAT_EQ(again.all<mav::LandingTarget>().back().x, 3.0f);
  std::filesystem::remove_all(dir);
}

TEST(MavlinkPort, ADeviceThatCannotBeOpenedIsAnErrorAtStart) {
  Running r;
  EXPECT_TRUE(r.start(SerialAddress{"/dev/no-such-radio", 57600}));
}

// The vehicle's side, as the simulator's autopilot has it: nothing can go before anyone has
// sent; then each reply goes to the last sender.
TEST(MavlinkTransport, ListeningOnUdpItAnswersWhoeverSentLast) {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket probe(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  const uint16_t port = probe.local_endpoint().port();
  probe.close();  // a free port, for the listener
  auto listener = mav::make_transport(io, UdpAddress{"127.0.0.1", port, true});
  std::vector<uint8_t> heard;
  ASSERT_FALSE(listener->open([&](std::span<const uint8_t> b) {
    heard.assign(b.begin(), b.end());
    listener->send({0x42, static_cast<uint8_t>(b.size())});
  }));
  listener->send({1, 2, 3});
  EXPECT_EQ(listener->failures(), 1u);  // nobody to send to yet
  for (int k = 0; k < 2; ++k) {
    boost::asio::ip::udp::socket peer(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
    const std::vector<uint8_t> hello(3 + k, 0x11);
    peer.send_to(boost::asio::buffer(hello), {boost::asio::ip::make_address("127.0.0.1"), port});
    while (heard.size() != hello.size()) io.run_one();
    std::array<uint8_t, 16> buf{};
    boost::asio::ip::udp::endpoint from;
    ASSERT_EQ(peer.receive_from(boost::asio::buffer(buf), from), 2u);
    EXPECT_EQ(buf[0], 0x42);
    EXPECT_EQ(buf[1], hello.size());
  }
  listener->close();
}

TEST(MavlinkPort, OverUdpTheTargetsGoToTheAddressAndAnswersComeBackFromIt) {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket autopilot(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  Running r;
  ASSERT_FALSE(r.start(UdpAddress{"127.0.0.1", autopilot.local_endpoint().port()}));
  r.answer(4.0);
  Received got;
  boost::asio::ip::udp::endpoint station;
  std::array<uint8_t, 2048> buf{};
  while (got.all<mav::LandingTarget>().empty()) {
    const size_t n = autopilot.receive_from(boost::asio::buffer(buf), station);
    got.feed({buf.data(), n});
  }
  EXPECT_FLOAT_EQ(got.all<mav::LandingTarget>()[0].x, 4.0f);
  std::vector<uint8_t> request;
  mav::append_message(mav::Timesync{0, 77, 0, 0}, 0, 1, 1, request);
  autopilot.send_to(boost::asio::buffer(request), station);
  for (bool answered = false; !answered;) {
    const size_t n = autopilot.receive_from(boost::asio::buffer(buf), station);
    got.feed({buf.data(), n});
    for (const auto& ts : got.all<mav::Timesync>()) answered = answered || ts.ts1 == 77;
  }
}

}  // namespace
}  // namespace alight::protocol::mavlink
