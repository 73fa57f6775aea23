// The signed link end to end: our client and server with one key, and a hand-driven peer that
// forges, replays and corrupts commands against a signed server. Each bad message is dropped,
// counted and logged, and the session goes on.
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <future>
#include <map>
#include <mutex>
#include <thread>

#include "eventually.hpp"
#include "protocol/auth.hpp"
#include "protocol/codec.hpp"
#include "protocol/crc32c.hpp"
#include "protocol/link/link_client.hpp"
#include "protocol/link/link_server.hpp"
#include "protocol/wire.hpp"

namespace alight::protocol {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;
using alight::testing::eventually;

auth::Key key_of(uint8_t b) {
  auth::Key k;
  k.fill(b);
  return k;
}

class SignedServer {
 public:
  explicit SignedServer(const auth::Key& key) {
    ServerParams p;
    p.bind_address = "127.0.0.1";
    p.port = 0;
    p.peer_timeout_s = 0.5;
    LinkServer::Handlers h;
    h.on_connected = [this](SessionId id, const Hello&) {
      std::lock_guard l(mu);
      sessions[id] = server->session(id);
    };
    h.on_message = [this](SessionId id, Message&& m) {
      if (std::holds_alternative<Command>(m)) ++commands;
      if (const auto* f = std::get_if<ImageFrame>(&m)) {
        ++images;
        // Two images and one telemetry a round (the overtaking test): an image of a round whose
        // telemetry is already here was overtaken on the wire.
        if (static_cast<int>(f->frame_seq / 2) < telemetry) ++overtaken;
      }
      if (std::holds_alternative<Telemetry>(m)) {
        ++telemetry;
        server->send(id, TargetState{42, 7});
      }
    };
    Hello hello;
    hello.role = Role::kGroundStation;
    server = std::make_unique<LinkServer>(io, p, clock, hello, h);
    server->set_key(key);
    EXPECT_FALSE(server->start());
    thread = std::thread([this] { io.run(); });
  }
  ~SignedServer() {
    asio::post(io, [this] { server->stop(); });
    guard.reset();
    thread.join();
  }
  std::shared_ptr<Connection> only_session() {
    std::lock_guard l(mu);
    return sessions.empty() ? nullptr : sessions.begin()->second;
  }

  common::SteadyClock clock;
  asio::io_context io;
  asio::executor_work_guard<asio::io_context::executor_type> guard{io.get_executor()};
  std::unique_ptr<LinkServer> server;
  std::thread thread;
  std::mutex mu;
  std::map<SessionId, std::shared_ptr<Connection>> sessions;
  std::atomic<int> commands{0}, images{0}, telemetry{0}, overtaken{0};
};

TEST(SignedLink, OurClientAndServerWithOneKeyTalk) {
  SignedServer gs(key_of(3));
  asio::io_context io;
  auto guard = asio::make_work_guard(io);
  common::SteadyClock clock;
  std::atomic<int> answers{0};
  LinkClient::Handlers h;
  h.on_message = [&](Message&& m) {
    if (const auto* t = std::get_if<TargetState>(&m); t && t->capture_time_ns == 42) ++answers;
  };
  ClientParams cp;
  cp.port = gs.server->port();
  LinkClient client(io, cp, clock, Hello{}, h);
  client.set_key(key_of(3));
  client.start();
  std::thread t([&] { io.run(); });
  ASSERT_TRUE(eventually([&] { return client.connected(); }));
  for (int i = 0; i < 5; ++i) client.post(Telemetry{});
  EXPECT_TRUE(eventually([&] { return answers == 5; }));
  const auto s = gs.only_session();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->stats().auth_unsigned + s->stats().auth_bad_signature + s->stats().auth_replayed, 0u);
  asio::post(io, [&] {
    client.stop();
    guard.reset();
  });
  t.join();
}

// Never-dropped messages overtake a waiting image on the wire. The counters must still leave in
// order, or the station drops the image as a replay: a drone streaming at 60 Hz beside its
// heartbeats and telemetry would lose frames all the time.
TEST(SignedLink, AnImageOvertakenByTelemetryIsNotTakenForAReplay) {
  SignedServer gs(key_of(4));
  asio::io_context io;
  auto guard = asio::make_work_guard(io);
  common::SteadyClock clock;
  ClientParams cp;
  cp.port = gs.server->port();
  LinkClient client(io, cp, clock, Hello{}, {});
  client.set_key(key_of(4));
  client.start();
  std::thread t([&] { io.run(); });
  ASSERT_TRUE(eventually([&] { return client.connected(); }));
  // Each round: one image into the write, a second behind it, and telemetry that goes ahead of
  // the second; then a pause for the link to empty.
  constexpr int kRounds = 200;
  for (int i = 0; i < kRounds; ++i) {
    for (int k = 0; k < 2; ++k) {
      ImageFrame f;
      f.frame_seq = static_cast<uint32_t>(2 * i + k);
      f.width = 320;
      f.height = 240;
      f.format = PixelFormat::kGray8;
      f.pixels.assign(320 * 240, static_cast<uint8_t>(i));
      client.post(std::move(f));
    }
    client.post(Telemetry{});
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_TRUE(eventually([&] { return gs.telemetry == kRounds; }));
  std::promise<uint64_t> replaced;
  asio::post(io, [&] { replaced.set_value(client.connection() ? client.connection()->stats().images_replaced.load() : 0); });
  const uint64_t images_replaced = replaced.get_future().get();
  const auto s = gs.only_session();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->stats().auth_replayed.load(), 0u);
  EXPECT_EQ(s->stats().auth_unsigned + s->stats().auth_bad_signature, 0u);
  EXPECT_TRUE(eventually([&] { return gs.images + images_replaced == 2 * kRounds; }))
      << gs.images << " images received, " << images_replaced << " replaced by newer ones at the sender";
  EXPECT_GT(gs.overtaken, 0) << "no image arrived after the telemetry sent after it: this did not test the overtaking";
  std::printf("%d images received (%d overtaken by telemetry), %llu replaced at the sender (latest wins), %d telemetry\n",
              gs.images.load(), gs.overtaken.load(), static_cast<unsigned long long>(images_replaced), gs.telemetry.load());
  asio::post(io, [&] {
    client.stop();
    guard.reset();
  });
  t.join();
}

// A drone by hand: reads the station's Hello for its session nonce, then sends what it likes.
class HandDrone {
 public:
  explicit HandDrone(uint16_t port) : socket_(io_) {
    socket_.connect({asio::ip::make_address("127.0.0.1"), port});
    std::vector<uint8_t> buf(4096);
    while (!server_nonce_) {
      const size_t n = socket_.read_some(asio::buffer(buf));
      for (auto r = dec_.feed(std::span(buf).first(n));; r = dec_.feed({})) {
        if (r.status != DecodeStatus::kComplete) break;
        Message m;
        if (!decode_message(dec_.frame(), m)) {
          if (const auto* h = std::get_if<Hello>(&m)) server_nonce_ = h->session_nonce;
        }
      }
    }
  }
  // The frame of m, signed with key for the station's session (or not at all), counter given.
  std::vector<uint8_t> frame(const Message& m, const std::optional<auth::Key>& key, uint64_t counter, bool hello = false) {
    if (!key) return encode_frame(m, seq_++);
    std::vector<uint8_t> payload, out;
    encode_payload(m, payload);
    const auth::Context c{static_cast<uint8_t>(Role::kDrone), hello ? auth::Nonce{} : *server_nonce_};
    auth::append_signed_frame(*key, c, static_cast<uint8_t>(type_of(m)), seq_++, payload, counter, out);
    return out;
  }
  void write(const std::vector<uint8_t>& b) { asio::write(socket_, asio::buffer(b)); }

 private:
  asio::io_context io_;
  asio::ip::tcp::socket socket_;
  FrameDecoder dec_;
  std::optional<auth::Nonce> server_nonce_;
  uint32_t seq_ = 0;
};

TEST(SignedLink, ForgedReplayedOtherKeyAndFlippedCommandsAreDroppedAndTheSessionGoesOn) {
  const auto key = key_of(3);
  SignedServer gs(key);
  HandDrone drone(gs.server->port());
  drone.write(drone.frame(Hello{}, key, 1, true));
  drone.write(drone.frame(Heartbeat{}, key, 2));  // signed for this session: the proof of the key
  ASSERT_TRUE(eventually([&] { return gs.only_session() != nullptr; }));
  const auto s = gs.only_session();
  const Command kill{9, CommandKind::kKill, ""};
  const auto settle = [] { std::this_thread::sleep_for(50ms); };

  drone.write(drone.frame(kill, std::nullopt, 0));  // forged: unsigned
  EXPECT_TRUE(eventually([&] { return s->stats().auth_unsigned == 1; }));
  drone.write(drone.frame(kill, key_of(4), 2));  // signed with another key
  EXPECT_TRUE(eventually([&] { return s->stats().auth_bad_signature == 1; }));
  settle();
  EXPECT_EQ(gs.commands, 0);

  const auto real = drone.frame(kill, key, 3);  // a real command, captured on the way
  drone.write(real);
  EXPECT_TRUE(eventually([&] { return gs.commands == 1; }));
  drone.write(real);  // the capture, replayed
  EXPECT_TRUE(eventually([&] { return s->stats().auth_replayed == 1; }));

  auto flipped = drone.frame(kill, key, 4);  // one payload bit flipped, the CRC redone
  flipped[kHeaderSize + 2] ^= 0x01;
  store_u32(flipped.data() + flipped.size() - 4, crc32c(std::span(flipped).first(flipped.size() - 4)));
  drone.write(flipped);
  EXPECT_TRUE(eventually([&] { return s->stats().auth_bad_signature == 2; }));
  settle();
  EXPECT_EQ(gs.commands, 1);

  drone.write(drone.frame(kill, key, 5));  // and a good one still gets through
  EXPECT_TRUE(eventually([&] { return gs.commands == 2; }));
  EXPECT_TRUE(s->open());
}

TEST(SignedLink, AnUnsignedPeerNeverGetsASession) {
  SignedServer gs(key_of(3));
  HandDrone drone(gs.server->port());
  drone.write(drone.frame(Hello{}, std::nullopt, 0));
  drone.write(drone.frame(Command{1, CommandKind::kStartMission, ""}, std::nullopt, 0));
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(gs.only_session(), nullptr) << "its Hello was not verified";
  EXPECT_EQ(gs.commands, 0);
}

}  // namespace
}  // namespace alight::protocol
