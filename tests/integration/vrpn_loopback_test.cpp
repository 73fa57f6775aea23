// VRPN over real loopback sockets: the captured sessions replayed by a scripted peer, our
// client against our server in both modes, and peers that misbehave.
#include <gtest/gtest.h>

#include "eventually.hpp"

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "protocol/vrpn/mocap_client.hpp"
#include "protocol/vrpn/mocap_server.hpp"
#include "../unit/protocol/vrpn/vrpn_vectors.hpp"
#include "vrpn_udp_peers.hpp"

namespace alight::protocol::vrpn {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;
using namespace std::chrono_literals;
using SteadyTime = std::chrono::steady_clock;

using alight::testing::eventually;

// A MocapClient on its own io thread, recording every pose.
class ClientRunner {
 public:
  explicit ClientRunner(MocapClientParams p) {
    p.reconnect_min_s = 0.02;
    p.reconnect_max_s = 0.1;
    p.lob_retry_s = 0.05;
    client_ = std::make_unique<MocapClient>(io_, std::move(p), clock_, [this](const BodyPose& pose) {
      std::lock_guard lock(mu_);
      poses_.push_back(pose);
    });
    client_->start();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~ClientRunner() {
    asio::post(io_, [this] {
      client_->stop();
      guard_.reset();
    });
    thread_.join();
  }
  std::vector<BodyPose> poses() {
    std::lock_guard lock(mu_);
    return poses_;
  }
  size_t count(size_t body) {
    std::lock_guard lock(mu_);
    return std::count_if(poses_.begin(), poses_.end(), [&](const BodyPose& p) { return p.body == body; });
  }
  MocapClient& client() { return *client_; }
  int64_t now() const { return clock_.now().count(); }

 private:
  common::SteadyClock clock_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> guard_{io_.get_executor()};
  std::unique_ptr<MocapClient> client_;
  std::thread thread_;
  std::mutex mu_;
  std::vector<BodyPose> poses_;
};

// The bodies a recorded session reports (tracker@sensor of its Pos_Quat messages), in order of
// first appearance.
std::vector<BodySpec> bodies_of(const std::vector<testing::ExpectedMessage>& expected) {
  std::vector<BodySpec> out;
  for (const auto& e : expected) {
    const BodySpec b{e.sender_name, e.sensor};
    if (e.type_name == kPosQuatType && std::find(out.begin(), out.end(), b) == out.end()) out.push_back(b);
  }
  return out;
}

// Writes bytes to a socket in random pieces, with a pause now and then so the pieces arrive as
// separate reads.
void write_in_random_splits(tcp::socket& s, const std::vector<uint8_t>& bytes, uint32_t seed) {
  std::mt19937 rng(seed);
  size_t pos = 0;
  while (pos < bytes.size()) {
    const size_t n = std::min<size_t>(1 + rng() % 97, bytes.size() - pos);
    asio::write(s, asio::buffer(bytes.data() + pos, n));
    pos += n;
    if (rng() % 8 == 0) std::this_thread::sleep_for(1ms);
  }
}

void expect_poses_match(const std::string& session, const std::vector<BodyPose>& got,
                        const std::vector<BodySpec>& bodies) {
  const auto expected = testing::read_expected(session);
  std::vector<testing::ExpectedMessage> poses;
  for (const auto& e : expected) {
    if (e.type_name == kPosQuatType) poses.push_back(e);
  }
  ASSERT_EQ(got.size(), poses.size()) << session;
  for (size_t i = 0; i < got.size(); ++i) {
    const auto& e = poses[i];
    SCOPED_TRACE(session + " pose at offset " + std::to_string(e.offset));
    EXPECT_EQ(bodies[got[i].body], (BodySpec{e.sender_name, e.sensor}));
    // The identity transform ("ned", scale 1) passes the server's doubles through exactly.
    EXPECT_EQ(got[i].p_world.x(), e.v[0]);
    EXPECT_EQ(got[i].p_world.y(), e.v[1]);
    EXPECT_EQ(got[i].p_world.z(), e.v[2]);
    EXPECT_EQ(got[i].q_world_body.x(), e.q[0]);
    EXPECT_EQ(got[i].q_world_body.y(), e.q[1]);
    EXPECT_EQ(got[i].q_world_body.z(), e.q[2]);
    EXPECT_EQ(got[i].q_world_body.w(), e.q[3]);
    EXPECT_NEAR(got[i].server_time_s, e.sec + e.usec * 1e-6, 1e-6);
  }
}

class Replay : public ::testing::TestWithParam<std::string> {};

TEST_P(Replay, RecordedServerBytesThroughARealSocketDecodeExactly) {
  const std::string session = GetParam();
  const auto dir = testing::vector_dir(session);
  const auto server_bytes = testing::read_bytes(dir + "/tcp_server_to_client.bin");
  const auto bodies = bodies_of(testing::read_expected(session));
  asio::io_context io;
  MocapClientParams p;
  p.bodies = bodies;
  p.axes = *axis_preset("ned");
  p.silence_timeout_s = 10;

  if (!testing::is_udp_session(session)) {
    tcp::acceptor acceptor(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    p.server_port = acceptor.local_endpoint().port();
    p.mode = TransportMode::kTcp;
    ClientRunner runner(p);
    tcp::socket peer(io);
    acceptor.accept(peer);
    std::vector<uint8_t> cookie(kCookieSize);
    asio::read(peer, asio::buffer(cookie));
    EXPECT_FALSE(check_cookie(cookie));
    write_in_random_splits(peer, server_bytes, 7);
    EXPECT_TRUE(eventually([&] { return runner.client().stats().messages > 0 && runner.poses().size() >= bodies.size(); }));
    std::this_thread::sleep_for(200ms);
    expect_poses_match(session, runner.poses(), bodies);
    EXPECT_EQ(runner.client().stats().malformed, 0u);
    return;
  }

  // UDP mode: the scripted peer takes the client's connection request, connects back, writes
  // the recorded TCP bytes, then sends the recorded datagrams to the UDP port the client names.
  udp::socket lob(io, udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  p.server_port = lob.local_endpoint().port();
  p.mode = TransportMode::kUdp;
  ClientRunner runner(p);
  std::vector<uint8_t> req(256);
  udp::endpoint from;
  const size_t n = lob.receive_from(asio::buffer(req), from);
  const std::string text(reinterpret_cast<const char*>(req.data()), n);
  ASSERT_EQ(text.back(), '\0');
  const auto space = text.find(' ');
  ASSERT_NE(space, std::string::npos);
  EXPECT_EQ(text.substr(0, space), "127.0.0.1");
  tcp::socket peer(io);
  peer.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<uint16_t>(std::stoi(text.substr(space + 1)))));
  // The client's cookie, then its UDP description.
  StreamDecoder d;
  std::optional<udp::endpoint> data_to;
  std::vector<uint8_t> buf(1024);
  while (!data_to) {
    const size_t got = peer.read_some(asio::buffer(buf));
    std::span<const uint8_t> in(buf.data(), got);
    while (true) {
      const auto r = d.feed(in);
      in = in.subspan(r.consumed);
      ASSERT_NE(r.status, StreamDecoder::Status::kInvalid);
      if (r.status == StreamDecoder::Status::kMessage && d.header().type == kUdpDescription) {
        data_to = udp::endpoint(asio::ip::make_address(*parse_udp_description(d.payload())),
                                static_cast<uint16_t>(d.header().sender));
      }
      if (r.status == StreamDecoder::Status::kNeedMore && in.empty()) break;
    }
  }
  write_in_random_splits(peer, server_bytes, 11);
  std::this_thread::sleep_for(300ms);  // the descriptions must be in before the data
  const auto datagrams = testing::read_bytes(dir + "/udp_server_to_client_datagrams_concatenated.bin");
  size_t at = 0;
  for (size_t size : testing::read_datagram_sizes(session)) {
    lob.send_to(asio::buffer(datagrams.data() + at, size), *data_to);
    at += size;
    std::this_thread::sleep_for(1ms);
  }
  std::this_thread::sleep_for(300ms);
  expect_poses_match(session, runner.poses(), bodies);
}

// VRPN's UDP mode has the server connect back to a listener the client opened. Another host
// that connects there first (here 127.0.0.2, with the real server's recorded bytes) is closed
// at once and the client keeps listening for the server; datagrams from any other address
// than the server's are ignored.
TEST(VrpnUdp, AConnectBackOrADatagramFromAnotherHostIsRefused) {
  const std::string session = "02_spin_printdevices_udp";
  const auto bodies = bodies_of(testing::read_expected(session));
  testing::RecordedUdpServer server(session);
  MocapClientParams p;
  p.bodies = bodies;
  p.axes = *axis_preset("ned");
  p.silence_timeout_s = 10;
  p.server_port = server.request_port();
  p.mode = TransportMode::kUdp;
  ClientRunner runner(p);
  server.take_request();
  EXPECT_EQ(server.impostor_connects(), 0u) << "the client spoke to the impostor";
  ASSERT_TRUE(eventually([&] { return runner.client().foreign_connects() == 1; }));
  EXPECT_FALSE(runner.client().connected());
  EXPECT_TRUE(runner.poses().empty());

  // The real server now connects back to the same listener and is taken.
  server.connect_back();
  ASSERT_TRUE(eventually([&] { return runner.client().connected(); }));
  std::this_thread::sleep_for(300ms);  // the descriptions must be in before the data
  server.send_datagrams(true);
  ASSERT_TRUE(eventually([&] { return runner.client().foreign_datagrams() == server.datagram_count(); }));
  EXPECT_TRUE(runner.poses().empty());
  server.send_datagrams(false);
  std::this_thread::sleep_for(300ms);
  expect_poses_match(session, runner.poses(), bodies);
}

INSTANTIATE_TEST_SUITE_P(Vrpn, Replay, ::testing::ValuesIn(testing::all_sessions()),
                         [](const auto& info) { return info.param.substr(0, 2); });

// Our server on its own thread, publishing two bodies at 100 Hz.
class ServerRunner {
 public:
  explicit ServerRunner(uint16_t port = 0) {
    MocapServerParams p;
    p.port = port;
    p.trackers = {"drone", "Rigid Body 1"};
    server_ = std::make_unique<MocapServer>(io_, p);
    const auto ec = server_->start();
    EXPECT_FALSE(ec) << ec.message();
    port_ = server_->port();
    thread_ = std::thread([this] { io_.run(); });
    publisher_ = std::thread([this] {
      double t = 1000;
      while (!stop_) {
        t += 0.01;
        server_->publish("drone", 0, {t, 1, -1}, Eigen::Quaterniond::Identity(), std::nullopt, t);
        if (publish_second_) {
          server_->publish("Rigid Body 1", 0, {0, 2, 0}, Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.5, 0, 0), t);
        }
        std::this_thread::sleep_for(10ms);
      }
    });
  }
  ~ServerRunner() {
    stop_ = true;
    publisher_.join();
    asio::post(io_, [this] {
      server_->stop();
      guard_.reset();
    });
    thread_.join();
  }
  uint16_t port() const { return port_; }
  std::atomic<bool> publish_second_{true};

 private:
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> guard_{io_.get_executor()};
  std::unique_ptr<MocapServer> server_;
  uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::thread publisher_;
};

class OurClientOurServer : public ::testing::TestWithParam<TransportMode> {};

TEST_P(OurClientOurServer, SeveralBodiesAndAServerRestart) {
  auto server = std::make_unique<ServerRunner>();
  const uint16_t port = server->port();
  MocapClientParams p;
  p.server_port = port;
  p.mode = GetParam();
  p.bodies = {{"drone", 0}, {"Rigid Body 1", 0}};
  p.axes = *axis_preset("ned");
  ClientRunner runner(p);
  ASSERT_TRUE(eventually([&] { return runner.count(0) > 20 && runner.count(1) > 20; }));
  EXPECT_TRUE(runner.client().connected());
  const auto last = runner.poses().back();
  EXPECT_TRUE(last.velocity_valid);
  // Body 1's velocity comes from the server; body 0's is estimated: 0.01 m per 0.01 s.
  for (const auto& pose : runner.poses()) {
    if (pose.body == 1 && pose.velocity_valid) {
      EXPECT_TRUE(pose.velocity_from_server);
    }
  }
  const auto b0 = runner.client().latest(0);
  ASSERT_TRUE(b0);
  EXPECT_NEAR(b0->v_world.x(), 1.0, 0.05);

  server.reset();
  ASSERT_TRUE(eventually([&] { return !runner.client().connected(); }));
  const size_t before = runner.count(0);
  server = std::make_unique<ServerRunner>(port);
  ASSERT_TRUE(eventually([&] { return runner.count(0) > before + 20; }));
  EXPECT_EQ(runner.client().connects(), 2u);
}

INSTANTIATE_TEST_SUITE_P(Vrpn, OurClientOurServer, ::testing::Values(TransportMode::kTcp, TransportMode::kUdp),
                         [](const auto& info) { return info.param == TransportMode::kTcp ? "Tcp" : "Udp"; });

TEST(VrpnHealth, ABodyThatStopsReportingGoesStale) {
  ServerRunner server;
  MocapClientParams p;
  p.server_port = server.port();
  p.bodies = {{"drone", 0}, {"Rigid Body 1", 0}, {"never", 0}};
  p.stale_after_s = 0.2;
  ClientRunner runner(p);
  ASSERT_TRUE(eventually([&] { return runner.count(1) > 5; }));
  EXPECT_FALSE(runner.client().stale(0, runner.now()));
  EXPECT_FALSE(runner.client().stale(1, runner.now()));
  EXPECT_TRUE(runner.client().stale(2, runner.now()));
  server.publish_second_ = false;
  EXPECT_TRUE(eventually([&] { return runner.client().stale(1, runner.now()); }));
  EXPECT_FALSE(runner.client().stale(0, runner.now()));
}

TEST(VrpnServer, AnswersTheRealClientsRecordedRequests) {
  // Session 05's vrpn_print_devices: cookie, its descriptions, five pings for Tracker0.
  MocapServerParams sp;
  sp.port = 0;
  sp.trackers = {"Tracker0"};
  asio::io_context io;
  MocapServer server(io, sp);
  ASSERT_FALSE(server.start());
  std::thread t([&] { io.run_for(1500ms); });
  tcp::socket s(io);
  s.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), server.port()));
  asio::write(s, asio::buffer(testing::read_bytes(testing::vector_dir("05_posegen_printdevices_tcp") + "/tcp_client_to_server.bin")));
  std::map<int32_t, std::string> senders, types;
  int pongs = 0;
  bool cookie = false;
  StreamDecoder d;
  std::vector<uint8_t> buf(4096);
  const auto end = SteadyTime::now() + 1000ms;
  s.non_blocking(true);
  while (SteadyTime::now() < end && pongs < 5) {
    boost::system::error_code ec;
    const size_t n = s.read_some(asio::buffer(buf), ec);
    if (ec) {
      std::this_thread::sleep_for(5ms);
      continue;
    }
    std::span<const uint8_t> in(buf.data(), n);
    while (true) {
      const auto r = d.feed(in);
      in = in.subspan(r.consumed);
      ASSERT_NE(r.status, StreamDecoder::Status::kInvalid);
      if (r.status == StreamDecoder::Status::kCookie) cookie = true;
      if (r.status == StreamDecoder::Status::kMessage) {
        const auto& h = d.header();
        if (h.type == kSenderDescription) senders[h.sender] = *parse_description(d.payload());
        else if (h.type == kTypeDescription) types[h.sender] = *parse_description(d.payload());
        else if (types[h.type] == kPongType && senders[h.sender] == "Tracker0") ++pongs;
      }
      if (r.status == StreamDecoder::Status::kNeedMore && in.empty()) break;
    }
  }
  t.join();
  EXPECT_TRUE(cookie);
  EXPECT_EQ(pongs, 5);
}

// A scripted server that sends what it is told to a connecting client, then waits.
class ScriptedServer {
 public:
  ScriptedServer() : acceptor_(io_, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0)) {}
  uint16_t port() const { return acceptor_.local_endpoint().port(); }
  // Accepts one connection, sends bytes, and reports whether the client hung up within 2 s.
  bool client_hangs_up_after(const std::vector<uint8_t>& bytes) {
    tcp::socket s(io_);
    acceptor_.accept(s);
    std::vector<uint8_t> cookie(kCookieSize);
    asio::read(s, asio::buffer(cookie));
    asio::write(s, asio::buffer(bytes));
    s.non_blocking(true);
    const auto end = SteadyTime::now() + 2000ms;
    std::vector<uint8_t> buf(256);
    while (SteadyTime::now() < end) {
      boost::system::error_code ec;
      s.read_some(asio::buffer(buf), ec);
      if (ec && ec != asio::error::would_block) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }

 private:
  asio::io_context io_;
  tcp::acceptor acceptor_;
};

std::vector<uint8_t> cookie_bytes() {
  const auto c = make_cookie();
  return {c.begin(), c.end()};
}

TEST(VrpnMalformed, BadCookieWrongVersionAndBadLengthsAreRejectedAndRetried) {
  ScriptedServer server;
  MocapClientParams p;
  p.server_port = server.port();
  p.bodies = {{"Tracker0", 0}};
  ClientRunner runner(p);
  std::vector<std::vector<uint8_t>> cases;
  cases.push_back(std::vector<uint8_t>(kCookieSize, 'x'));  // not a cookie
  auto v8 = cookie_bytes();
  v8[12] = '8';  // "vrpn: ver. 08.38"
  cases.push_back(v8);
  for (uint32_t len : {8u, kMaxLength + 8}) {
    auto c = cookie_bytes();
    std::vector<uint8_t> m;
    append_message(m, 0, 0, 0, kSenderDescription, 0, description_payload("Tracker0"));
    m[0] = static_cast<uint8_t>(len >> 24);
    m[1] = static_cast<uint8_t>(len >> 16);
    m[2] = static_cast<uint8_t>(len >> 8);
    m[3] = static_cast<uint8_t>(len);
    c.insert(c.end(), m.begin(), m.end());
    cases.push_back(c);
  }
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_TRUE(server.client_hangs_up_after(cases[i])) << "case " << i;
  }
  EXPECT_EQ(runner.poses().size(), 0u);
  // Each time the client came back: it is still retrying, nothing crashed.
  EXPECT_TRUE(server.client_hangs_up_after(cases[0]));
}

TEST(VrpnMalformed, TruncatedMessageAndUnknownSenderAreSurvived) {
  ScriptedServer server;
  MocapClientParams p;
  p.server_port = server.port();
  p.bodies = {{"Tracker0", 0}};
  p.silence_timeout_s = 0.5;
  ClientRunner runner(p);
  auto bytes = cookie_bytes();
  append_message(bytes, 0, 0, 1, kSenderDescription, 0, description_payload("Tracker0"));
  append_message(bytes, 0, 0, 4, kTypeDescription, 1, description_payload(std::string(kPosQuatType)));
  append_message(bytes, 5, 0, 9, 4, 2, pos_quat_payload({}));  // sender 9 was never described
  append_message(bytes, 5, 0, 1, 4, 3, pos_quat_payload({}));  // a good one
  std::vector<uint8_t> cut;
  append_message(cut, 6, 0, 1, 4, 4, pos_quat_payload({}));
  bytes.insert(bytes.end(), cut.begin(), cut.begin() + 30);  // and a message cut short
  // The client keeps the connection (the rest may still come) until the silence timeout.
  EXPECT_TRUE(server.client_hangs_up_after(bytes));
  EXPECT_EQ(runner.poses().size(), 1u);
  EXPECT_EQ(runner.client().stats().unknown_sender, 1u);
}

}  // namespace
}  // namespace alight::protocol::vrpn
