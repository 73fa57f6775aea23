// Loopback TCP tests of the link: real sockets on 127.0.0.1, real threads, real time. Bounds on
// times are generous (a loaded 2-core CI machine); they check behaviour, not speed.
#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <future>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "common/camera_config.hpp"
#include "common/config.hpp"
#include "eventually.hpp"
#include "protocol/codec.hpp"
#include "protocol/link/link_client.hpp"
#include "protocol/link/link_params.hpp"
#include "protocol/link/link_server.hpp"

namespace alight::protocol {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// Polls cond until it holds or the timeout passes.
using alight::testing::eventually;

ImageFrame small_image(uint32_t seq) {
  ImageFrame f;
  f.capture_time_ns = 1000 + seq;
  f.frame_seq = seq;
  f.width = 320;
  f.height = 240;
  f.format = PixelFormat::kGray8;
  f.pixels.assign(320 * 240, static_cast<uint8_t>(seq));
  return f;
}

// A ground-station-like server on its own thread that answers each ImageFrame with a
// TargetState echoing it, optionally after a delay (a slow pipeline).
class EchoServer {
 public:
  explicit EchoServer(uint16_t port = 0, std::chrono::milliseconds handle_delay = 0ms, double peer_timeout_s = 0.3)
      : delay_(handle_delay) {
    ServerParams p;
    p.bind_address = "127.0.0.1";
    p.port = port;
    p.peer_timeout_s = peer_timeout_s;
    p.heartbeat_period_s = 0.05;
    Hello hello;
    hello.role = Role::kGroundStation;
    hello.software = "echo server";
    LinkServer::Handlers h;
    h.on_connected = [this](SessionId, const Hello&) { ++connected_; };
    h.on_message = [this](SessionId id, Message&& m) {
      if (const auto* f = std::get_if<ImageFrame>(&m)) {
        if (delay_ > 0ms) std::this_thread::sleep_for(delay_);
        TargetState t;
        t.capture_time_ns = f->capture_time_ns;
        t.frame_seq = f->frame_seq;
        ++images_;
        server_->send(id, t);
      } else if (const auto* t = std::get_if<Telemetry>(&m)) {
        std::lock_guard lock(mu_);
        telemetry_seen_.push_back(t->loop_overruns);
      }
    };
    h.on_disconnected = [this](SessionId, const std::string& reason) {
      std::lock_guard lock(mu_);
      drop_reasons_.push_back(reason);
    };
    server_ = std::make_unique<LinkServer>(io_, p, clock_, hello, h);
    const auto ec = server_->start();
    EXPECT_FALSE(ec) << ec.message();
    port_ = server_->port();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~EchoServer() { stop(); }

  void stop() {
    if (!thread_.joinable()) return;
    asio::post(io_, [this] {
      server_->stop();
      guard_.reset();
    });
    thread_.join();
  }

  uint16_t port() const { return port_; }
  std::vector<std::string> drop_reasons() {
    std::lock_guard lock(mu_);
    return drop_reasons_;
  }
  std::vector<uint32_t> telemetry_seen() {
    std::lock_guard lock(mu_);
    return telemetry_seen_;
  }
  std::atomic<int> connected_{0};
  std::atomic<int> images_{0};

 private:
  common::SteadyClock clock_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> guard_{io_.get_executor()};
  std::unique_ptr<LinkServer> server_;
  std::chrono::milliseconds delay_;
  uint16_t port_ = 0;
  std::thread thread_;
  std::mutex mu_;
  std::vector<std::string> drop_reasons_;
  std::vector<uint32_t> telemetry_seen_;
};

// A drone-like LinkClient on its own thread, recording the answers.
class DroneClient {
 public:
  explicit DroneClient(uint16_t port, double peer_timeout_s = 0.3) {
    ClientParams p;
    p.host = "127.0.0.1";
    p.port = port;
    p.peer_timeout_s = peer_timeout_s;
    p.heartbeat_period_s = 0.05;
    p.reconnect_min_s = 0.02;
    p.reconnect_max_s = 0.2;
    Hello hello;
    hello.role = Role::kDrone;
    hello.drone_id = "test-drone";
    LinkClient::Handlers h;
    h.on_message = [this](Message&& m) {
      if (const auto* t = std::get_if<TargetState>(&m)) {
        std::lock_guard lock(mu_);
        answered_.insert(t->frame_seq);
        ++answers_;
      }
    };
    h.on_disconnected = [this](const std::string&) { ++disconnects_; };
    client_ = std::make_unique<LinkClient>(io_, p, clock_, hello, h);
    client_->start();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~DroneClient() {
    asio::post(io_, [this] {
      client_->stop();
      guard_.reset();
    });
    thread_.join();
  }
  void post(Message m) { client_->post(std::move(m)); }
  bool connected() const { return client_->connected(); }
  uint64_t connects() const { return client_->connects(); }
  size_t answers() {
    std::lock_guard lock(mu_);
    return answers_;
  }
  std::set<uint32_t> answered() {
    std::lock_guard lock(mu_);
    return answered_;
  }
  // Runs f on the client's thread and waits for its result.
  template <class F>
  auto on_thread(F f) {
    std::packaged_task<decltype(f())()> task(f);
    auto fut = task.get_future();
    asio::post(io_, [&task] { task(); });
    return fut.get();
  }
  uint64_t images_replaced() {
    return on_thread([this] {
      const auto c = client_->connection();
      return c ? c->stats().images_replaced.load() : uint64_t{0};
    });
  }
  std::atomic<int> disconnects_{0};

 private:
  common::SteadyClock clock_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> guard_{io_.get_executor()};
  std::unique_ptr<LinkClient> client_;
  std::thread thread_;
  std::mutex mu_;
  std::set<uint32_t> answered_;
  size_t answers_ = 0;
};

// A hand-driven socket for peers that misbehave.
class RawPeer {
 public:
  explicit RawPeer(uint16_t port) : socket_(io_) {
    socket_.connect({asio::ip::make_address("127.0.0.1"), port});
  }
  void write(const std::vector<uint8_t>& bytes) { asio::write(socket_, asio::buffer(bytes)); }
  void send(const Message& m) { write(encode_frame(m, seq_++)); }
  // True once the server has closed the connection (reads to EOF or error within timeout).
  bool closed_by_server(std::chrono::milliseconds timeout) {
    socket_.non_blocking(true);
    const auto end = Clock::now() + timeout;
    std::vector<uint8_t> buf(65536);
    while (Clock::now() < end) {
      boost::system::error_code ec;
      socket_.read_some(asio::buffer(buf), ec);
      if (ec && ec != asio::error::would_block) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
  void close() { socket_.close(); }

 private:
  asio::io_context io_;
  asio::ip::tcp::socket socket_;
  uint32_t seq_ = 0;
};

Hello drone_hello(const char* id) {
  Hello h;
  h.role = Role::kDrone;
  h.drone_id = id;
  return h;
}

TEST(LinkLoopback, ThousandFramesAt60HzAnsweredWhileMisbehavingClientsAreDropped) {
  EchoServer server;
  DroneClient drone(server.port());
  ASSERT_TRUE(eventually([&] { return drone.connected(); }));

  std::mt19937 rng(1);
  const auto period = std::chrono::microseconds(16667);
  auto next = Clock::now();
  std::unique_ptr<RawPeer> garbage, staller, half_frame;
  for (uint32_t i = 0; i < 1000; ++i) {
    drone.post(small_image(i));
    if (i == 100) {
      // Random bytes from the start: dropped at the first invalid frame.
      garbage = std::make_unique<RawPeer>(server.port());
      std::vector<uint8_t> junk(4096);
      for (auto& b : junk) b = static_cast<uint8_t>(rng());
      garbage->write(junk);
    }
    if (i == 200) {
      // Connects, says Hello, then stalls: dropped by the read deadline.
      staller = std::make_unique<RawPeer>(server.port());
      staller->send(drone_hello("staller"));
    }
    if (i == 300) {
      // Hello, then half of a frame, then gone.
      half_frame = std::make_unique<RawPeer>(server.port());
      half_frame->send(drone_hello("half"));
      auto f = encode_frame(small_image(7), 1);
      f.resize(f.size() / 2);
      half_frame->write(f);
      half_frame->close();
    }
    if (i == 400) {
      EXPECT_TRUE(garbage->closed_by_server(2000ms));
    }
    if (i == 500) {
      EXPECT_TRUE(staller->closed_by_server(2000ms));
    }
    // The checks above block this loop for a while on a slow machine (QEMU): start the pacing
    // again from now, rather than catching up in a burst the 60 Hz drone would never send.
    if (i == 400 || i == 500) next = Clock::now();
    next += period;
    std::this_thread::sleep_until(next);
  }
  // On a shared 2-core VM the 16.7 ms pace is now and then missed by a frame or two, under QEMU
  // when the host is busy (reproduced with both cores loaded) and on the host too (4 of 1,000
  // in one host run with nothing else running); the link then does what it is built to do,
  // newest wins. Up to 1 % may be replaced, each one accounted for: a server that a misbehaving
  // client stalled for the 300 ms of its silence timeout would lose 18 in a row.
  constexpr uint64_t kMayBeReplaced = 10;
  EXPECT_TRUE(eventually([&] { return drone.answers() + drone.images_replaced() >= 1000; }))
      << drone.answers() << " answers, " << drone.images_replaced() << " images replaced, "
      << server.images_.load() << " images at the server";
  EXPECT_EQ(drone.answers() + drone.images_replaced(), 1000u);
  EXPECT_LE(drone.images_replaced(), kMayBeReplaced);
  EXPECT_EQ(drone.answered().size(), drone.answers());
  EXPECT_EQ(*drone.answered().rbegin(), 999u) << "the newest frame always goes";
  EXPECT_EQ(drone.connects(), 1u);
  EXPECT_EQ(drone.disconnects_.load(), 0);

  const auto reasons = server.drop_reasons();
  ASSERT_EQ(reasons.size(), 3u);
  auto has = [&](const std::string& s) {
    return std::any_of(reasons.begin(), reasons.end(), [&](const std::string& r) { return r.find(s) != std::string::npos; });
  };
  EXPECT_TRUE(has("protocol error")) << reasons[0];
  EXPECT_TRUE(has("silent"));
  // The half-frame peer is noticed by whichever comes first: its FIN, the reset its unread
  // bytes (our heartbeats) cause, or our next write failing.
  EXPECT_TRUE(has("peer closed") || has("reset") || has("write failed"));
}

// Sends images one at a time, each after the previous one's answer (images are latest-wins,
// so a burst would be thinned out by design).
void send_answered(DroneClient& drone, uint32_t first, uint32_t count) {
  for (uint32_t i = first; i < first + count; ++i) {
    drone.post(small_image(i));
    ASSERT_TRUE(eventually([&] { return drone.answered().contains(i); })) << "frame " << i;
  }
}

TEST(LinkLoopback, ClientReconnectsAfterServerRestartAndResumes) {
  auto server = std::make_unique<EchoServer>();
  const uint16_t port = server->port();
  DroneClient drone(port);
  ASSERT_TRUE(eventually([&] { return drone.connected(); }));
  send_answered(drone, 0, 10);

  server.reset();  // killed
  ASSERT_TRUE(eventually([&] { return !drone.connected(); }));
  // The client is marked down before its disconnect handler runs, so wait for both.
  EXPECT_TRUE(eventually([&] { return drone.disconnects_.load() == 1; }));
  // Frames sent while there is no server are dropped (counted), not queued.
  for (uint32_t i = 10; i < 20; ++i) drone.post(small_image(i));

  server = std::make_unique<EchoServer>(port);  // restarted on the same port
  ASSERT_TRUE(eventually([&] { return drone.connected(); }));
  EXPECT_EQ(drone.connects(), 2u);
  send_answered(drone, 20, 10);
  EXPECT_EQ(drone.answers(), 20u);
  EXPECT_FALSE(drone.answered().contains(15));
}

TEST(LinkLoopback, ClientKeepsRetryingWhileNoServerListens) {
  uint16_t port;
  {
    EchoServer probe;  // find a free port, then free it
    port = probe.port();
  }
  DroneClient drone(port);
  std::this_thread::sleep_for(500ms);  // several refused connects, with backoff
  EXPECT_FALSE(drone.connected());
  EchoServer server(port);
  EXPECT_TRUE(eventually([&] { return drone.connected(); }));
}

TEST(LinkLoopback, ImagesAreLatestWinsButTelemetryIsNeverDropped) {
  // The server's pipeline takes 15 ms a frame; the drone sends as fast as it can. Images pile
  // up in no queue (older ones are replaced), every telemetry message arrives, in order.
  // The slow server sleeps on its network thread, which also delays its heartbeats and its
  // reads (a real one works off that thread): longer timeouts on both ends keep this test
  // about latest-wins alone, under sanitizers too.
  EchoServer server(0, 15ms, 3.0);
  DroneClient drone(server.port(), 3.0);
  ASSERT_TRUE(eventually([&] { return drone.connected(); }));
  constexpr uint32_t kImages = 300;
  for (uint32_t i = 0; i < kImages; ++i) {
    drone.post(small_image(i));
    if (i % 6 == 0) {
      Telemetry t;
      t.loop_overruns = i;  // a marker of order
      drone.post(t);
    }
  }
  ASSERT_TRUE(eventually([&] { return server.telemetry_seen().size() == kImages / 6; }, 15000ms));
  const auto seen = server.telemetry_seen();
  for (size_t k = 0; k < seen.size(); ++k) EXPECT_EQ(seen[k], 6 * k);
  const auto replaced = drone.images_replaced();
  EXPECT_GT(replaced, 0u);
  // Every image was either delivered or replaced by a newer one; the newest always arrives.
  ASSERT_TRUE(eventually([&] { return drone.answered().contains(kImages - 1); }, 15000ms));
  EXPECT_EQ(static_cast<uint64_t>(server.images_.load()) + replaced, kImages);
}

TEST(LinkLoopback, ServerDropsAPeerWhoseFirstMessageIsNotHello) {
  EchoServer server;
  RawPeer peer(server.port());
  peer.send(Heartbeat{1, 0, 0});
  EXPECT_TRUE(peer.closed_by_server(2000ms));
  ASSERT_TRUE(eventually([&] { return server.drop_reasons().size() == 1; }));
  EXPECT_NE(server.drop_reasons()[0].find("not Hello"), std::string::npos);
}

TEST(LinkLoopback, MalformedMessageIsRejectedButTheSessionGoesOn) {
  EchoServer server;
  RawPeer peer(server.port());
  peer.send(drone_hello("raw"));
  // A well-framed ImageFrame whose pixel count disagrees with its size.
  ImageFrame bad = small_image(1);
  bad.pixels.resize(10);
  peer.send(bad);
  peer.send(small_image(2));
  ASSERT_TRUE(eventually([&] { return server.images_.load() == 1; }));
  EXPECT_FALSE(peer.closed_by_server(200ms));
}

// The shipped configurations agree with the compiled default port, which is not ArduPilot
// SITL's MAVLink port (5760, the link's first choice).
TEST(LinkParams, TheShippedConfigsListenAndConnectOnTheDefaultPort) {
  auto station = common::Config::from_file(common::config_path("ground_station.yaml"));
  auto drone = common::Config::from_file(common::config_path("drone_app.yaml"));
  EXPECT_EQ(station.get(server_param_table()).port, kDefaultLinkPort);
  EXPECT_EQ(drone.get(client_param_table()).port, kDefaultLinkPort);
  EXPECT_EQ(ServerParams{}.port, kDefaultLinkPort);
  EXPECT_EQ(ClientParams{}.port, kDefaultLinkPort);
  EXPECT_NE(kDefaultLinkPort, 5760);
}

}  // namespace
}  // namespace alight::protocol
