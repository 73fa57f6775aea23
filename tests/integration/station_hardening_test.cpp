// The real ground_station against hostile and broken peers over loopback: a drone's Hello
// replayed from other connections, a flood of connections, and clients that send nothing
// but bad frames while a drone flies. Each test states what it measured.
#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio.hpp>
#include <mutex>
#include <numeric>
#include <sstream>

#include "child_process.hpp"
#include "eventually.hpp"
#include "fake_autopilot.hpp"
#include "protocol/auth.hpp"
#include "protocol/codec.hpp"
#include "protocol/link/link_client.hpp"

namespace alight {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;
using alight::testing::eventually;
using alight::testing::read_file;
using alight::testing::spawn;
using asio::ip::tcp;

const std::string kBin = ALIGHT_BIN_DIR;
const std::string kOut = ALIGHT_TEST_OUTPUT_DIR;

std::string new_key(const std::string& name, protocol::auth::Key& key) {
  const std::string file = kOut + "/" + name + ".key";
  std::remove(file.c_str());
  EXPECT_EQ(protocol::auth::create_key_file(file), "");
  EXPECT_EQ(protocol::auth::load_key_file(file, key), "");
  return file;
}

size_t open_descriptors(pid_t pid) {
  const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
  size_t n = 0;
  if (DIR* d = opendir(dir.c_str())) {
    while (const dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n;
}

size_t count(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// A drone on our own link client (drone_app's), on its own io thread: answers every command,
// and times the station's answer to each frame it posts.
class TestDrone {
 public:
  TestDrone(int port, const protocol::auth::Key* key, const std::string& id) {
    protocol::ClientParams cp;
    cp.port = static_cast<uint16_t>(port);
    protocol::LinkClient::Handlers h;
    h.on_message = [this](protocol::Message&& m) {
      if (const auto* c = std::get_if<protocol::Command>(&m)) {
        client_->send(protocol::CommandAck{c->command_id, c->kind, true, "motors stopped"});
      } else if (const auto* t = std::get_if<protocol::TargetState>(&m)) {
        std::lock_guard l(mu_);
        const auto it = sent_ns_.find(t->frame_seq);
        if (it != sent_ns_.end()) latency_ms_.push_back((clock_.now().count() - it->second) / 1e6);
      }
    };
    protocol::Hello hello;
    hello.drone_id = id;
    client_ = std::make_unique<protocol::LinkClient>(io_, cp, clock_, hello, h);
    if (key) client_->set_key(*key);
    client_->start();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~TestDrone() {
    asio::post(io_, [this] {
      client_->stop();
      guard_.reset();
    });
    thread_.join();
  }
  bool connected() const { return client_->connected(); }
  // One 320x240 gray frame of nothing: the station answers it without a detection. With a
  // position, the frame carries it as the drone's mocap pose (level, heading north).
  void post_frame(const std::optional<Eigen::Vector3d>& p_world = std::nullopt) {
    protocol::ImageFrame f;
    if (p_world) {
      f.pose_valid = true;
      f.p_world_body = *p_world;
    }
    f.frame_seq = seq_++;
    f.width = 320;
    f.height = 240;
    f.pixels.assign(320 * 240, 128);
    f.capture_time_ns = clock_.now().count();
    {
      std::lock_guard l(mu_);
      sent_ns_[f.frame_seq] = f.capture_time_ns;
    }
    client_->post(std::move(f));
  }
  // Reply latencies since the last call, sorted.
  std::vector<double> take_latencies() {
    std::lock_guard l(mu_);
    auto out = std::move(latency_ms_);
    latency_ms_.clear();
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  common::SteadyClock clock_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> guard_{io_.get_executor()};
  std::unique_ptr<protocol::LinkClient> client_;
  std::thread thread_;
  std::mutex mu_;
  std::map<uint32_t, int64_t> sent_ns_;
  std::vector<double> latency_ms_;
  uint32_t seq_ = 0;
};

// Posts a frame every 33 ms for that long; the reply latencies, sorted.
std::vector<double> fly_for(TestDrone& drone, std::chrono::milliseconds how_long) {
  const auto end = std::chrono::steady_clock::now() + how_long;
  while (std::chrono::steady_clock::now() < end) {
    drone.post_frame();
    std::this_thread::sleep_for(33ms);
  }
  std::this_thread::sleep_for(100ms);
  return drone.take_latencies();
}

double p99(const std::vector<double>& v) { return v.empty() ? 1e9 : v[std::min(v.size() - 1, v.size() * 99 / 100)]; }

// What a signed drone sends first, before it has the station's Hello: its Hello and its
// heartbeats, all under the all-zero nonce. Taken off the wire from our own link client.
std::vector<uint8_t> capture_first_frames(const protocol::auth::Key& key, const std::string& drone_id) {
  asio::io_context io;
  tcp::acceptor acceptor(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  TestDrone drone(acceptor.local_endpoint().port(), &key, drone_id);
  tcp::socket s(io);
  acceptor.accept(s);
  std::vector<uint8_t> bytes;
  const auto until = std::chrono::steady_clock::now() + 350ms;
  s.non_blocking(true);
  while (std::chrono::steady_clock::now() < until) {
    uint8_t buf[4096];
    boost::system::error_code ec;
    const size_t n = s.read_some(asio::buffer(buf), ec);
    if (!ec) bytes.insert(bytes.end(), buf, buf + n);
    std::this_thread::sleep_for(5ms);
  }
  return bytes;
}

std::string run_command(const std::vector<std::string>& args, const std::string& out_file) {
  const pid_t pid = spawn(args, out_file);
  int status = 0;
  waitpid(pid, &status, 0);
  return read_file(out_file) + (WIFEXITED(status) ? "\nexit " + std::to_string(WEXITSTATUS(status)) : "\nkilled");
}

// A signed drone's first frames replayed from 24 other connections: before, each one became a
// phantom drone of the same id, and the operator's kill was refused ("several drones are
// connected") three times in three. Now none of them proves the key on its own connection,
// none counts, each is dropped, and the kill reaches the real drone.
TEST(StationHardening, AReplayedHelloMakesNoPhantomDroneAndTheKillGoesThrough) {
  protocol::auth::Key key;
  const std::string key_file = new_key("replay", key);
  const auto captured = capture_first_frames(key, "real-drone");
  ASSERT_GT(captured.size(), 100u);
  testing::Station gs(kBin, kOut + "/replay_ground_station.log", {"--key", key_file});
  TestDrone drone(gs.port, &key, "real-drone");
  ASSERT_TRUE(eventually([&] { return drone.connected(); }));
  asio::io_context io;
  std::vector<tcp::socket> replays;
  for (int i = 0; i < 24; ++i) {
    replays.emplace_back(io);
    replays.back().connect({asio::ip::make_address("127.0.0.1"), static_cast<uint16_t>(gs.port)});
    asio::write(replays.back(), asio::buffer(captured));
  }
  std::this_thread::sleep_for(300ms);
  for (int k = 0; k < 3; ++k) {
    const auto out = run_command({kBin + "/ground_station", "command", "kill", "--drone", "real-drone", "--server",
                                  "127.0.0.1:" + std::to_string(gs.port), "--key", key_file, "--timeout", "5"},
                                 kOut + "/replay_command.txt");
    EXPECT_NE(out.find("kill accepted: motors stopped"), std::string::npos) << out;
    EXPECT_NE(out.find("exit 0"), std::string::npos) << out;
  }
  // Past hello_timeout_s every replayed session is dropped, for not having proved the key.
  int closed = 0;
  for (auto& s : replays) {
    boost::system::error_code ec;
    uint8_t buf[4096];
    const auto until = std::chrono::steady_clock::now() + 5s;
    s.non_blocking(true);
    while (!ec && std::chrono::steady_clock::now() < until) {
      s.read_some(asio::buffer(buf), ec);
      if (ec == asio::error::would_block) {
        ec.clear();
        std::this_thread::sleep_for(10ms);
      }
    }
    closed += ec ? 1 : 0;
  }
  EXPECT_EQ(closed, 24);
  const std::string log = read_file(gs.log);
  EXPECT_NE(log.find("dropped before it was ready"), std::string::npos) << log;
  EXPECT_EQ(count(log, "drone 'real-drone' (session"), 1u) << log;
  EXPECT_EQ(log.find("connected again"), std::string::npos) << log;
}

// A flood of 500 connections against a signed station serving a drone: the station keeps at
// most link.max_sessions of them (the unproven ones rotating), the drone's replies keep their
// median and stay within a frame period, and once they are closed the memory is back.
TEST(StationHardening, AFloodOfConnectionsIsBoundedAndTheDroneIsStillAnswered) {
  protocol::auth::Key key;
  const std::string key_file = new_key("flood", key);
  const auto hello_bytes = capture_first_frames(key, "someone");
  testing::Station gs(kBin, kOut + "/flood_ground_station.log", {"--key", key_file});
  TestDrone drone(gs.port, &key, "flood-drone");
  ASSERT_TRUE(eventually([&] { return drone.connected(); }));
  const auto fly = [&](std::chrono::milliseconds how_long) { return fly_for(drone, how_long); };
  fly(1000ms);  // the pipeline warms up
  const auto unloaded = fly(3000ms);
  const long idle_kb = testing::proc_status(gs.pid, "VmRSS");
  const size_t fds_idle = open_descriptors(gs.pid);
  const long threads_idle = testing::proc_status(gs.pid, "Threads");
  asio::io_context io;
  std::vector<tcp::socket> flood;
  long peak_kb = 0, threads_during = 0;
  size_t fds_during = 0;
  std::thread flooder([&] {
    for (int i = 0; i < 500; ++i) {
      if (i == 400) {  // in full flow: the station's own count, taken from outside
        peak_kb = testing::proc_status(gs.pid, "VmRSS");
        fds_during = open_descriptors(gs.pid);
        threads_during = testing::proc_status(gs.pid, "Threads");
      }
      flood.emplace_back(io);
      boost::system::error_code ec;
      flood.back().connect({asio::ip::make_address("127.0.0.1"), static_cast<uint16_t>(gs.port)}, ec);
      // Half say Hello (a replayed one, which never proves the key), half say nothing.
      if (!ec && i % 2 == 0) asio::write(flood.back(), asio::buffer(hello_bytes), ec);
      std::this_thread::sleep_for(4ms);
    }
  });
  const auto loaded = fly(3000ms);
  flooder.join();
  for (auto& s : flood) {
    boost::system::error_code ec;
    s.close(ec);
  }
  std::this_thread::sleep_for(3000ms);
  const long after_kb = testing::proc_status(gs.pid, "VmRSS");
  const auto after = fly(1000ms);
  const std::string log = read_file(gs.log);
  std::printf("reply latency: unloaded p50 %.2f ms p99 %.2f ms (%zu); under 500 connections p50 %.2f ms p99 %.2f ms (%zu)\n",
              unloaded[unloaded.size() / 2], p99(unloaded), unloaded.size(), loaded[loaded.size() / 2], p99(loaded),
              loaded.size());
  std::printf("RSS: idle %ld kB, during the flood %ld kB, 3 s after %ld kB; descriptors %zu idle, %zu during; threads %ld, %ld\n",
              idle_kb, peak_kb, after_kb, fds_idle, fds_during, threads_idle, threads_during);
  ASSERT_GT(unloaded.size(), 60u);
  ASSERT_GT(loaded.size(), 60u);
  // The typical reply is not slowed, and the slowest stay within the drone's frame period
  // (30 Hz here). Not relative to the unloaded p99: of 90 replies that is the second slowest,
  // which moves by 15 ms from run to run on a shared 2-core machine (7 ms one run, 24 ms under
  // the flood in another, with the same medians); a station that the flood starved would be
  // hundreds of milliseconds late.
  EXPECT_LE(loaded[loaded.size() / 2], unloaded[unloaded.size() / 2] + 5.0)
      << "the flood slowed the drone's replies";
  EXPECT_LT(p99(loaded), 33.0) << "the flood slowed the drone's slowest replies";
  EXPECT_LT(after_kb, 2 * idle_kb);
  EXPECT_GE(after.size(), 20u) << "the drone is no longer answered";
  // The unproven ones rotate: at most link.max_unproven_sessions (8) of them at a time, and a
  // ninth being accepted.
  EXPECT_GT(fds_during, fds_idle) << "the flood did not reach the station";
  EXPECT_LE(fds_during, fds_idle + 9);
  EXPECT_EQ(threads_during, threads_idle);
  EXPECT_NE(log.find("dropped for a newer connection"), std::string::npos) << log;
  EXPECT_EQ(count(log, "drone 'flood-drone' (session"), 1u);
}

// CPU seconds a process has used (user and system), from /proc/PID/stat.
double cpu_seconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::istringstream rest(stat.substr(stat.rfind(')') + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14 || i == 15) ticks += std::stod(field);  // utime, stime
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// Out of file descriptors (a station started with ulimit -n 32 and 60 connections held open):
// before, the accept was retried at once, some 230,000 times in 3 s at a whole core. Now it
// waits between tries; the station stays idle, and serves again once descriptors free up.
TEST(StationHardening, OutOfDescriptorsTheAcceptWaitsInsteadOfSpinning) {
  rlimit old{};
  getrlimit(RLIMIT_NOFILE, &old);
  rlimit low = old;
  low.rlim_cur = 32;
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &low), 0);
  testing::Station gs(kBin, kOut + "/emfile_ground_station.log", {"--set", "link.max_unproven_sessions=100",
                                                                   "--set", "link.max_sessions=100"});
  setrlimit(RLIMIT_NOFILE, &old);
  asio::io_context io;
  std::vector<tcp::socket> held;
  for (int i = 0; i < 60; ++i) {
    held.emplace_back(io);
    boost::system::error_code ec;
    held.back().connect({asio::ip::make_address("127.0.0.1"), static_cast<uint16_t>(gs.port)}, ec);
  }
  std::this_thread::sleep_for(300ms);
  const double cpu0 = cpu_seconds(gs.pid);
  std::this_thread::sleep_for(2s);
  const double cpu = cpu_seconds(gs.pid) - cpu0;
  const std::string log = read_file(gs.log);
  std::printf("out of descriptors: %.3f s of CPU in 2 s\n", cpu);
  EXPECT_NE(log.find("accept failed"), std::string::npos) << "the limit was never reached";
  EXPECT_LT(cpu, 0.3) << "the accept loop spins";
  held.clear();
  std::this_thread::sleep_for(1s);  // the held ones are gone: descriptors are free again
  tcp::socket late(io);
  late.connect({asio::ip::make_address("127.0.0.1"), static_cast<uint16_t>(gs.port)});
  asio::write(late, asio::buffer(protocol::encode_frame(protocol::Hello{}, 0)));
  std::vector<uint8_t> buf(256);
  boost::system::error_code ec;
  EXPECT_GT(late.read_some(asio::buffer(buf), ec), 0u) << "no Hello back once descriptors were free: " << ec.message();
}

// A client without the key that sends nothing but frames the station cannot take, again and
// again: before, every one was decoded and logged (a million warning lines in 3 s). Now each
// connection is dropped after link.max_rejected_per_s of them, and the log gets at most a line
// a second for the lot.
TEST(StationHardening, AFloodOfBadFramesIsDroppedAndBarelyLogged) {
  for (const bool signed_station : {true, false}) {
    SCOPED_TRACE(signed_station ? "signed station" : "unsigned station");
    protocol::auth::Key key;
    const std::string key_file = new_key("badframes", key);
    std::vector<std::string> extra;
    if (signed_station) extra = {"--key", key_file};
    testing::Station gs(kBin, kOut + "/badframes_ground_station.log", extra);
    TestDrone drone(gs.port, signed_station ? &key : nullptr, "well-behaved");
    ASSERT_TRUE(eventually([&] { return drone.connected(); }));
    fly_for(drone, 1000ms);  // the pipeline warms up
    const auto unloaded = fly_for(drone, 3000ms);
    // An unsigned Hello, then well-framed messages whose payloads are garbage.
    std::vector<uint8_t> hello = protocol::encode_frame(protocol::Hello{}, 0);
    std::vector<uint8_t> junk;
    for (uint32_t i = 1; i <= 200; ++i) {
      const std::vector<uint8_t> payload(40, static_cast<uint8_t>(i));
      protocol::append_frame(static_cast<uint8_t>(protocol::MessageType::kTelemetry), i, payload, junk);
    }
    int connections = 0, closed = 0;
    uint64_t frames = 0;
    std::thread flooder([&] {
      asio::io_context io;
      const auto end = std::chrono::steady_clock::now() + 3s;
      while (std::chrono::steady_clock::now() < end) {
        tcp::socket s(io);
        boost::system::error_code ec;
        s.connect({asio::ip::make_address("127.0.0.1"), static_cast<uint16_t>(gs.port)}, ec);
        if (ec) continue;
        ++connections;
        asio::write(s, asio::buffer(hello), ec);
        while (!ec && std::chrono::steady_clock::now() < end) {
          asio::write(s, asio::buffer(junk), ec);
          if (!ec) frames += 200;
        }
        closed += ec ? 1 : 0;
      }
    });
    const auto loaded = fly_for(drone, 3000ms);
    flooder.join();
    std::this_thread::sleep_for(200ms);
    const std::string log = read_file(gs.log);
    const size_t lines = count(log, "\n");
    std::printf("%s: %d connections, %d closed by the station, %llu bad frames sent, %zu log lines; drone reply "
                "p50 %.2f ms p99 %.2f ms (%zu) unloaded, p50 %.2f ms p99 %.2f ms (%zu) during the flood\n",
                signed_station ? "signed" : "unsigned", connections, closed, static_cast<unsigned long long>(frames), lines,
                unloaded[unloaded.size() / 2], p99(unloaded), unloaded.size(), loaded[loaded.size() / 2], p99(loaded),
                loaded.size());
    EXPECT_GT(connections, 10) << "the station did not drop a client that sends only bad frames";
    EXPECT_GE(closed, connections - 1);
    EXPECT_GT(frames, 1000u);
    EXPECT_LT(lines, 200u) << log.substr(0, 4000);
    ASSERT_GT(unloaded.size(), 60u);
    ASSERT_GT(loaded.size(), 60u);
    // Before, the drone's replies went from p50 19 ms to p50 148 ms, p99 454 ms. The flooder
    // here reconnects thousands of times a second from this process, on the same two cores as
    // the station and the drone: the drone's p99 is held to one frame period at 30 Hz.
    EXPECT_LT(p99(loaded), 33.0) << "the flood slowed the drone's replies";
  }
}

// The station's check of the autopilot's local frame, with `--mavlink` to a stand-in PX4 that
// streams its pose: images whose mocap pose is where the autopilot says it is agree (the status
// line says so, no warning); an autopilot whose frame has its origin 2 m away is named in a
// warning with the offset, which a PX4 vehicle would otherwise land off by.
TEST(StationMavlink, AnAutopilotFrameAwayFromTheMocapsIsWarnedOfWithItsOffset) {
  common::SteadyClock clock;
  const Eigen::Vector3d at(0.5, 0.2, -1.2);
  for (const double off : {0.0, 2.0}) {
    testing::FakeAutopilot ap(clock, [&](int64_t) {
      return std::pair{Eigen::Vector3d(at + Eigen::Vector3d(off, 0, 0)),
                       Eigen::Quaterniond::Identity()};
    });
    const std::string name = off > 0 ? "frames_off" : "frames_agree";
    testing::Station gs(kBin, kOut + "/" + name + ".log",
                        {"--mavlink", "udp://127.0.0.1:" + std::to_string(ap.port())});
    TestDrone drone(gs.port, nullptr, name);
    ASSERT_TRUE(eventually([&] { return drone.connected(); }));
    const std::string want =
        off > 0
            ? "the autopilot's local frame is not the mocap's (2.00 m (x +2.00, y +0.00, z +0.00)"
            : "its frame and the mocap's 0.00 m (x +0.00, y +0.00, z +0.00) and 0 deg apart";
    EXPECT_TRUE(eventually(
        [&] {
          drone.post_frame(at);
          std::this_thread::sleep_for(30ms);
          return read_file(gs.log).find(want) != std::string::npos;
        },
        10s))
        << read_file(gs.log);
    EXPECT_EQ(gs.stop(), 0);
    if (off == 0) EXPECT_EQ(read_file(gs.log).find("is not the mocap's"), std::string::npos);
  }
}

}  // namespace
}  // namespace alight
