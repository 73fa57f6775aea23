// The motion-capture client as the real `ground_station mocap` runs it, against servers that
// lie: a host that is not the server connecting back to its UDP listener, non-finite values in
// the reports, and a flood of long sender names.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <limits>
#include <sstream>
#include <thread>

#include "child_process.hpp"
#include "eventually.hpp"
#include "vrpn_udp_peers.hpp"
#include "protocol/vrpn/wire.hpp"

namespace alight::protocol::vrpn {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;
using namespace std::chrono_literals;
using alight::testing::eventually;

const std::string kBin = ALIGHT_BIN_DIR;
const std::string kOut = ALIGHT_TEST_OUTPUT_DIR;

size_t count(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// `ground_station mocap` reading the given bodies from a server, its output in a file.
struct MocapCommand {
  pid_t pid = 0;
  std::string log;
  MocapCommand(const std::string& name, const std::string& server, const std::string& mode,
               const std::vector<std::string>& bodies)
      : log(kOut + "/" + name + "_ground_station_mocap.log") {
    // Quiet servers here are the test's pauses, not lost servers.
    std::vector<std::string> args{kBin + "/ground_station", "--set", "mocap.silence_timeout_s=30", "mocap", "--server",
                                  server, "--mode", mode, "--frame", "ned"};
    for (const auto& b : bodies) {
      args.push_back("--body");
      args.push_back(b);
    }
    pid = alight::testing::spawn(args, log);
  }
  std::string output() const { return alight::testing::read_file(log); }
  // SIGINT: it prints its counts and exits.
  std::string stop() {
    if (pid != 0) {
      kill(pid, SIGINT);
      int status = 0;
      waitpid(pid, &status, 0);
      pid = 0;
    }
    return output();
  }
  ~MocapCommand() { stop(); }
};

// A VRPN server of our own making, one TCP client at a time: the cookies, then whatever the
// test writes.
struct FakeServer {
  asio::io_context io;
  tcp::acceptor acceptor{io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0)};
  tcp::socket peer{io};
  uint32_t seq = 0;

  uint16_t port() const { return acceptor.local_endpoint().port(); }
  void accept() {
    acceptor.accept(peer);
    const auto cookie = make_cookie();
    asio::write(peer, asio::buffer(cookie));
    std::array<uint8_t, kCookieSize> theirs{};
    asio::read(peer, asio::buffer(theirs));
  }
  void send(int32_t sender, int32_t type, std::span<const uint8_t> payload, double t = 1000.0) {
    std::vector<uint8_t> out;
    const auto sec = static_cast<uint32_t>(t);
    append_message(out, sec, static_cast<uint32_t>((t - sec) * 1e6), sender, type, seq++, payload);
    asio::write(peer, asio::buffer(out));
  }
  void describe(int32_t id, int32_t kind, std::string_view name) { send(id, kind, description_payload(name)); }
  void report(int32_t sender, int32_t type, const Eigen::Vector3d& v, double t) {
    TrackerPayload p;
    p.vec = v;
    send(sender, type, type == 1 ? pos_quat_payload(p) : velocity_payload(p), t);
  }
};

// The lines of poses the command printed for a body (sensor 0).
size_t poses_printed(const std::string& output, const std::string& body) { return count(output, "\n" + body + "@0 "); }

// VRPN's UDP mode: the client asks the server to connect back to its listener. An impostor on
// 127.0.0.2 that connects there first with the real server's recorded bytes is closed unheard,
// the client keeps listening, takes the real server's connection, ignores the impostor's
// datagrams and prints the server's poses.
TEST(MocapHardening, TheRealCommandRefusesAConnectBackAndDatagramsFromAnotherHost) {
  testing::RecordedUdpServer server("02_spin_printdevices_udp");
  MocapCommand cmd("spoofed_connect_back", "127.0.0.1:" + std::to_string(server.request_port()), "udp", {"Tracker0"});
  server.take_request();
  EXPECT_EQ(server.impostor_connects(), 0u) << "the client spoke to the impostor";
  ASSERT_TRUE(eventually([&] { return cmd.output().find("refused a connection to our VRPN listener from 127.0.0.2") !=
                                      std::string::npos; }))
      << cmd.output();
  EXPECT_EQ(cmd.output().find("connected to VRPN server"), std::string::npos) << cmd.output();
  EXPECT_EQ(poses_printed(cmd.output(), "Tracker0"), 0u);

  server.connect_back();
  ASSERT_TRUE(eventually([&] { return cmd.output().find("connected to VRPN server") != std::string::npos; }))
      << cmd.output();
  std::this_thread::sleep_for(300ms);  // the descriptions are in before the datagrams
  server.send_datagrams(true);
  ASSERT_TRUE(eventually([&] { return cmd.output().find("ignored a datagram from 127.0.0.2") != std::string::npos; }))
      << cmd.output();
  EXPECT_EQ(poses_printed(cmd.output(), "Tracker0"), 0u) << cmd.output();
  server.send_datagrams(false);
  EXPECT_TRUE(eventually([&] { return poses_printed(cmd.output(), "Tracker0") > 0; })) << cmd.output();
}

// Non-finite and absurd values in every field the reports carry: none is printed, the
// velocity is dropped (a NaN velocity once reached the drone's motors as PWM 0), and the good
// reports around them still come through.
TEST(MocapHardening, TheRealCommandDropsNonFiniteReportsAndKeepsTheGoodOnes) {
  FakeServer server;
  MocapCommand cmd("non_finite", "127.0.0.1:" + std::to_string(server.port()), "tcp", {"drone"});
  server.accept();
  server.describe(0, kSenderDescription, "drone");
  server.describe(1, kTypeDescription, kPosQuatType);
  server.describe(2, kTypeDescription, kVelocityType);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  double t = 1000.0;
  for (const Eigen::Vector3d& bad : {Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, inf, 0), Eigen::Vector3d(0, 0, -inf),
                                    Eigen::Vector3d(1e300, 0, 0)}) {
    server.report(0, 1, {1, 2, -1}, t);
    server.report(0, 2, bad, t);  // a bad velocity
    t += 0.01;
    server.report(0, 1, bad, t);  // a bad position
    t += 0.01;
  }
  for (int i = 0; i < 20; ++i, t += 0.01) {
    server.report(0, 1, {1, 2, -1}, t);
    server.report(0, 2, {0.1, 0, 0}, t);
  }
  ASSERT_TRUE(eventually([&] { return poses_printed(cmd.output(), "drone") >= 24; })) << cmd.output();
  const std::string out = cmd.stop();
  EXPECT_EQ(poses_printed(out, "drone"), 24u) << out;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("drone@0 ", 0) != 0) continue;
    for (const char* bad : {"nan", "inf", "e+"}) EXPECT_EQ(line.find(bad), std::string::npos) << line;
  }
  EXPECT_NE(out.find("a report not finite or beyond a lab's bounds"), std::string::npos) << out;
  EXPECT_NE(out.find(", 8 malformed"), std::string::npos) << out;
}

// 6,144 sender names of 63 kB (before: 75 MB to 454 MB in 4 s): the names past VRPN's own
// 100-byte limit are dropped and counted, the client's memory stays where it was, and the
// body described after them is read.
TEST(MocapHardening, AFloodOfLongSenderNamesCostsTheRealCommandNoMemory) {
  FakeServer server;
  MocapCommand cmd("name_flood", "127.0.0.1:" + std::to_string(server.port()), "tcp", {"drone"});
  server.accept();
  server.describe(1, kTypeDescription, kPosQuatType);
  server.report(0, 1, {1, 2, -1}, 999.0);  // not described yet: only the process's start-up
  ASSERT_TRUE(eventually([&] { return alight::testing::proc_status(cmd.pid, "VmRSS") > 0; }));
  std::this_thread::sleep_for(300ms);
  const long before_kb = alight::testing::proc_status(cmd.pid, "VmRSS");
  const std::string long_name(63'000, 'x');
  for (int32_t id = 10; id < 10 + 6144; ++id) server.describe(id, kSenderDescription, long_name + std::to_string(id));
  server.describe(0, kSenderDescription, "drone");
  for (int i = 0; i < 10; ++i) server.report(0, 1, {1, 2, -1}, 1000.0 + 0.01 * i);
  ASSERT_TRUE(eventually([&] { return poses_printed(cmd.output(), "drone") >= 10; }, 20s)) << cmd.output().substr(0, 4000);
  const long after_kb = alight::testing::proc_status(cmd.pid, "VmRSS");
  std::printf("ground_station mocap: %ld kB before 6144 names of 63 kB, %ld kB after\n", before_kb, after_kb);
#ifndef __SANITIZE_ADDRESS__  // AddressSanitizer's quarantine keeps freed buffers resident for a while
  EXPECT_LT(after_kb, before_kb + 20 * 1024);
#endif
  EXPECT_NE(cmd.output().find("beyond"), std::string::npos) << cmd.output().substr(0, 4000);
}

}  // namespace
}  // namespace alight::protocol::vrpn
