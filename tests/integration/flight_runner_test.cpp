// FlightRunner's threads for real: a 200 Hz control loop on the steady clock flying the
// rigid-body plant through fake devices, a 60 Hz camera thread streaming to a loopback ground
// station that answers with the target's state, telemetry and commands on the real link.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <cstdlib>
#include <mutex>
#include <new>
#include <thread>

#include "../unit/drone_app/rigid_body_plant.hpp"
#include "drone_app/flight_runner.hpp"
#include "eventually.hpp"
#include "protocol/link/link_server.hpp"

// Allocations made on one watched thread (the control loop's), counted by the global operator
// new of this test binary.
namespace {
std::atomic<std::thread::id> g_watched{};
std::atomic<uint64_t> g_watched_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (std::this_thread::get_id() == g_watched.load(std::memory_order_relaxed)) ++g_watched_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace alight::drone_app {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;
using alight::testing::eventually;

// One world behind all the fake devices: the plant, integrated up to "now" at 1 kHz with the
// last motor command whenever anyone looks.
struct World {
  common::SteadyClock clock;
  std::mutex mu;
  testing::Plant plant;
  std::array<double, 4> cmd{};
  int64_t t_ns = 0;
  int disarms = 0;
  control::MixerParams mixer;
  World() {
    plant.floor_z = 0;
    plant.platform_xy = Eigen::Vector2d(0.3, -0.2);
    plant.platform_z = -0.2;
    t_ns = clock.now().count();
  }
  void advance() {  // with mu held
    const int64_t now = clock.now().count();
    while (t_ns + 1'000'000 <= now) {
      plant.step_motors(cmd, mixer.arm_m, mixer.yaw_per_thrust_m, 0.001);
      t_ns += 1'000'000;
    }
  }
};

struct FakeImu final : hal::Imu {
  World& w;
  explicit FakeImu(World& world) : w(world) {}
  std::optional<hal::ImuSample> latest() override {
    std::lock_guard l(w.mu);
    w.advance();
    return hal::ImuSample{w.t_ns, w.plant.w, w.plant.specific_force};
  }
  bool calibrated() const override { return true; }
};
struct FakeMotors final : hal::Motors {
  World& w;
  explicit FakeMotors(World& world) : w(world) {}
  bool arm() override { return true; }
  void disarm() override {
    std::lock_guard l(w.mu);
    w.advance();
    w.cmd = {};
    ++w.disarms;
  }
  void command(const std::array<double, 4>& f) override {
    std::lock_guard l(w.mu);
    w.advance();
    w.cmd = f;
  }
  bool fault() const override { return false; }
};
struct FakePose final : hal::PoseSource {
  World& w;
  explicit FakePose(World& world) : w(world) {}
  std::optional<hal::PoseSample> latest() override {
    std::lock_guard l(w.mu);
    w.advance();
    return hal::PoseSample{w.t_ns, w.plant.p, w.plant.q, w.plant.v, true};
  }
};
// The platform on mocap, as the lab's tracker would give it: still, where the test's station says.
struct FakeTargetPose final : hal::PoseSource {
  World& w;
  explicit FakeTargetPose(World& world) : w(world) {}
  std::optional<hal::PoseSample> latest() override {
    std::lock_guard l(w.mu);
    return hal::PoseSample{w.t_ns, Eigen::Vector3d(0.3, -0.2, -0.2), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), true};
  }
};
struct FakeAltimeter final : hal::Altimeter {
  World& w;
  explicit FakeAltimeter(World& world) : w(world) {}
  std::optional<hal::AltitudeSample> latest() override {
    std::lock_guard l(w.mu);
    return hal::AltitudeSample{w.t_ns, w.plant.contact ? 0.0 : 0.5};
  }
};
struct FakeBattery final : hal::Battery {
  std::optional<hal::BatterySample> latest() override { return hal::BatterySample{0, 12.0, 0.9}; }
};
struct FakeCamera final : hal::Camera {
  World& w;
  std::atomic<bool>& running;
  uint32_t seq = 0;
  FakeCamera(World& world, std::atomic<bool>& r) : w(world), running(r) {}
  std::optional<hal::CameraImage> next_frame() override {
    std::this_thread::sleep_for(16ms);
    if (!running) return std::nullopt;
    hal::CameraImage img;
    img.capture_time_ns = w.clock.now().count();
    img.frame_seq = seq++;
    img.width = 320;
    img.height = 240;
    img.gray.assign(320 * 240, 128);
    return img;
  }
};

TEST(FlightRunner, FliesAWholeLandingOverTheRealLinkAndObeysAKill) {
  World world;
  std::atomic<bool> camera_on{true};
  FakeImu imu(world);
  FakeMotors motors(world);
  FakePose pose(world);
  FakeAltimeter alt(world);
  FakeBattery battery;
  FakeCamera camera(world, camera_on);
  FakeTargetPose target(world);
  hal::Platform platform{world.clock, imu, motors, camera, pose, alt, battery, &target};

  // The ground station: answers each frame with the platform's state, seen when the drone's
  // pose says it is above it.
  asio::io_context gio;
  auto gguard = asio::make_work_guard(gio);
  std::mutex gmu;
  std::vector<protocol::Telemetry> telemetry;
  std::vector<protocol::CommandAck> acks;
  protocol::LinkServer* server_ptr = nullptr;
  protocol::SessionId drone_id = 0;
  protocol::LinkServer::Handlers sh;
  sh.on_connected = [&](protocol::SessionId id, const protocol::Hello&) { drone_id = id; };
  sh.on_message = [&](protocol::SessionId id, protocol::Message&& m) {
    if (const auto* f = std::get_if<protocol::ImageFrame>(&m)) {
      protocol::TargetState t;
      t.capture_time_ns = f->capture_time_ns;
      t.frame_seq = f->frame_seq;
      const double h = -0.2 - f->p_world_body.z();
      t.detected = f->pose_valid && h > 0.05 && (f->p_world_body.head<2>() - Eigen::Vector2d(0.3, -0.2)).norm() < 0.6 * h + 0.2;
      t.filter_valid = true;
      t.predicted.head<3>() = Eigen::Vector3d(0.3, -0.2, -0.2);
      t.covariance_diag.setConstant(0.01);
      server_ptr->send(id, t);
    } else if (const auto* tel = std::get_if<protocol::Telemetry>(&m)) {
      std::lock_guard l(gmu);
      telemetry.push_back(*tel);
    } else if (const auto* ack = std::get_if<protocol::CommandAck>(&m)) {
      std::lock_guard l(gmu);
      acks.push_back(*ack);
    }
  };
  protocol::ServerParams sp;
  sp.bind_address = "127.0.0.1";
  sp.port = 0;
  protocol::LinkServer server(gio, sp, world.clock, protocol::Hello{protocol::Role::kGroundStation, 1, "", "", "test"}, sh);
  server_ptr = &server;
  ASSERT_FALSE(server.start());
  std::thread gthread([&] { gio.run(); });

  // The drone.
  control::ControlConfig cc;
  mission::Params mp;
  mp.hover_altitude_m = 1.2;
  FlightCore core(cc, mp, FlightParams{});
  asio::io_context dio;
  auto dguard = asio::make_work_guard(dio);
  protocol::ClientParams cp;
  cp.port = server.port();
  FlightRunner* runner_ptr = nullptr;
  protocol::LinkClient::Handlers ch;
  ch.on_connected = [&](const protocol::Hello&) { runner_ptr->on_link(true); };
  ch.on_disconnected = [&](const std::string&) { runner_ptr->on_link(false); };
  ch.on_message = [&](protocol::Message&& m) {
    if (const auto* t = std::get_if<protocol::TargetState>(&m)) runner_ptr->on_target(*t);
    if (const auto* c = std::get_if<protocol::Command>(&m)) runner_ptr->on_command(*c);
  };
  protocol::LinkClient client(dio, cp, world.clock, protocol::Hello{}, ch);
  FlightRunner runner(platform, core, client, RunnerParams{});
  runner_ptr = &runner;
  client.start();
  std::thread dthread([&] { dio.run(); });
  runner.start();
  ASSERT_TRUE(eventually([&] { return drone_id != 0 && client.connected(); }));

  // Start, over the link, as an operator would. From here to the landing, every cycle and
  // every transition of the control loop is watched for allocations.
  g_watched = runner.control_thread_id();
  asio::post(gio, [&] { server.send(drone_id, protocol::Command{1, protocol::CommandKind::kStartMission, ""}); });
  EXPECT_TRUE(eventually([&] { return runner.state() == mission::State::kLanded; }, 40000ms)) << mission::name(runner.state());
  g_watched = std::thread::id{};
  EXPECT_EQ(g_watched_allocations.load(), 0u) << "the control loop allocated";
  EXPECT_GT(runner.loop_stats().cycles, 1000u);
  EXPECT_EQ(runner.transitions_dropped(), 0u);
  // Motors stop at the touchdown height; the drone then settles onto the plate.
  EXPECT_TRUE(eventually([&] {
    std::lock_guard l(world.mu);
    world.advance();
    return world.plant.contact;
  }));
  {
    std::lock_guard l(world.mu);
    EXPECT_NEAR(world.plant.p.z(), -0.2, 1e-9);  // on the platform
    EXPECT_LT((world.plant.p.head<2>() - Eigen::Vector2d(0.3, -0.2)).norm(), 0.05);
  }
  {
    std::lock_guard l(gmu);
    ASSERT_FALSE(acks.empty());
    EXPECT_TRUE(acks.front().accepted);
    bool saw_landed = false;
    for (const auto& t : telemetry) saw_landed = saw_landed || t.phase_name == "Landed";
    EXPECT_TRUE(saw_landed);
    EXPECT_GT(telemetry.back().loop_rate_hz, 150.f);
  }
  EXPECT_GT(runner.frames_sent(), 100u);

  // The kill path: the motors are stopped from the link's thread and the kill acknowledged,
  // whatever the mission is doing (here, landed: the path must still answer).
  const int disarms_before = [&] {
    std::lock_guard l(world.mu);
    return world.disarms;
  }();
  asio::post(gio, [&] { server.send(drone_id, protocol::Command{3, protocol::CommandKind::kKill, ""}); });
  EXPECT_TRUE(eventually([&] {
    std::lock_guard l(gmu);
    return acks.size() >= 2;
  }));
  {
    std::lock_guard l(world.mu);
    EXPECT_GT(world.disarms, disarms_before);
    EXPECT_EQ(world.cmd, (std::array<double, 4>{}));
  }
  const auto stats = runner.loop_stats();
  std::printf("loop: %.1f Hz, jitter p50 %.0f us p99 %.0f us max %.0f us, %llu overruns\n", stats.achieved_rate_hz,
              stats.jitter_p50_ns / 1e3, stats.jitter_p99_ns / 1e3, stats.jitter_max_ns / 1e3,
              static_cast<unsigned long long>(stats.overruns));

  camera_on = false;
  runner.stop();
  asio::post(dio, [&] {
    client.stop();
    dguard.reset();
  });
  dthread.join();
  asio::post(gio, [&] {
    server.stop();
    gguard.reset();
  });
  gthread.join();
}

}  // namespace
}  // namespace alight::drone_app
