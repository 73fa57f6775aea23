// FlightRunner's threads for real: a 200 Hz control loop on the steady clock flying the
// rigid-body plant through fake devices, a 60 Hz camera thread streaming to a loopback ground
// station that answers with the target's state, telemetry and commands on the real link; and
// the kill path while that loop is stuck in an overrun.
#include "drone_app/flight_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <condition_variable>
#include <cstdlib>
#include <map>
#include <mutex>
#include <new>
#include <string>
#include <thread>

#include "../unit/drone_app/rigid_body_plant.hpp"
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
  bool armed = false, killed = false;
  bool pose_lost = false;  // the drone's body out of the mocap's sight
  // Holds the control loop inside its IMU read while set: a cycle that overruns for as long
  // as a test wants.
  std::mutex gate_mu;
  std::condition_variable gate_cv;
  bool stall = false, stalled = false;
  control::MixerParams mixer;
  std::vector<hal::PoseSample> poses_given;  // every pose FakePose handed out
  std::map<uint32_t, int64_t> stamps;        // every image's stamp, by its sequence number
  std::map<uint32_t, int64_t> newest_pose;   // and the newest pose the loop had read by then
  World() {
    plant.floor_z = 0;
    plant.platform_xy = Eigen::Vector2d(0.3, -0.2);
    plant.platform_z = -0.2;
    t_ns = clock.now().count();
    // Room for a minute of the loop's reads, so that keeping them allocates nothing in the
    // loop, which the landing test holds to allocating nothing.
    poses_given.reserve(12'000);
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
    {
      std::unique_lock g(w.gate_mu);
      if (w.stall) {
        w.stalled = true;
        w.gate_cv.wait(g, [&] { return !w.stall; });
        w.stalled = false;
      }
    }
    std::lock_guard l(w.mu);
    w.advance();
    return hal::ImuSample{w.t_ns, w.plant.w, w.plant.specific_force};
  }
  bool calibrated() const override { return true; }
};
// Keeps hal::Motors' contract as the AR.Drone 2's board does: a command to disarmed motors is
// ignored, atomically with a disarm from another thread.
struct FakeMotors final : hal::Motors {
  World& w;
  explicit FakeMotors(World& world) : w(world) {}
  bool arm() override {
    std::lock_guard l(w.mu);
    if (w.killed) return false;
    w.armed = true;
    return true;
  }
  void kill() override {
    {
      std::lock_guard l(w.mu);
      w.killed = true;
    }
    disarm();
  }
  void disarm() override {
    std::lock_guard l(w.mu);
    w.advance();
    w.cmd = {};
    w.armed = false;
    ++w.disarms;
  }
  void command(const std::array<double, 4>& f) override {
    std::lock_guard l(w.mu);
    if (!w.armed) return;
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
    if (w.pose_lost) return std::nullopt;
    w.poses_given.push_back({w.t_ns, w.plant.p, w.plant.q, w.plant.v, true});
    return w.poses_given.back();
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
    {
      std::lock_guard l(w.mu);
      w.stamps[img.frame_seq] = img.capture_time_ns;
      w.newest_pose[img.frame_seq] = w.poses_given.empty() ? 0 : w.poses_given.back().time_ns;
    }
    img.width = 320;
    img.height = 240;
    img.gray.assign(320 * 240, 128);
    return img;
  }
};

// The fake devices, a loopback ground station that answers each frame with the platform's
// state (seen when the drone's pose says it is above it), and the drone's runner connected to it.
struct Rig {
  World world;
  std::atomic<bool> camera_on{true};
  FakeImu imu{world};
  FakeMotors motors{world};
  FakePose pose{world};
  FakeAltimeter alt{world};
  FakeBattery battery;
  FakeCamera camera{world, camera_on};
  FakeTargetPose target{world};
  hal::Platform platform{world.clock, imu, motors, camera, pose, alt, battery, &target};

  asio::io_context gio;
  asio::executor_work_guard<asio::io_context::executor_type> gguard = asio::make_work_guard(gio);
  std::mutex gmu;
  std::vector<protocol::Telemetry> telemetry;
  std::vector<protocol::CommandAck> acks;
  std::vector<protocol::ImageFrame> frames;  // as the station received them
  std::vector<mission::State> transitions;  // as the runner's reporter hands them over
  std::unique_ptr<protocol::LinkServer> server;
  std::atomic<protocol::SessionId> drone_id{0};
  std::thread gthread;

  control::ControlConfig cc;
  mission::Params mp;
  std::unique_ptr<FlightCore> core;
  asio::io_context dio;
  asio::executor_work_guard<asio::io_context::executor_type> dguard = asio::make_work_guard(dio);
  std::unique_ptr<protocol::LinkClient> client;
  std::unique_ptr<FlightRunner> runner;
  std::thread dthread;

  static RunnerParams quick() {
    RunnerParams rp;
    rp.telemetry_period_s = 0.2;
    return rp;
  }
  explicit Rig(RunnerParams rp = quick()) {
    protocol::LinkServer::Handlers sh;
    sh.on_connected = [this](protocol::SessionId id, const protocol::Hello&) { drone_id = id; };
    sh.on_message = [this](protocol::SessionId id, protocol::Message&& m) {
      if (const auto* f = std::get_if<protocol::ImageFrame>(&m)) {
        {
          std::lock_guard l(gmu);
          frames.push_back(*f);
          frames.back().pixels.clear();
        }
        protocol::TargetState t;
        t.capture_time_ns = f->capture_time_ns;
        t.frame_seq = f->frame_seq;
        const double h = -0.2 - f->p_world_body.z();
        t.detected = f->pose_valid && h > 0.05 && (f->p_world_body.head<2>() - Eigen::Vector2d(0.3, -0.2)).norm() < 0.6 * h + 0.2;
        t.filter_valid = true;
        t.predicted.head<3>() = Eigen::Vector3d(0.3, -0.2, -0.2);
        t.covariance_diag.setConstant(0.01);
        server->send(id, t);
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
    server = std::make_unique<protocol::LinkServer>(
        gio, sp, world.clock,
        protocol::Hello{protocol::Role::kGroundStation, protocol::kProtocolVersion, "", "", "test"},
        sh);
    EXPECT_FALSE(server->start());
    gthread = std::thread([this] { gio.run(); });

    mp.hover_altitude_m = 1.2;
    core = std::make_unique<FlightCore>(cc, mp, FlightParams{});
    protocol::ClientParams cp;
    cp.port = server->port();
    protocol::LinkClient::Handlers ch;
    ch.on_connected = [this](const protocol::Hello&) { runner->on_link(true); };
    ch.on_disconnected = [this](const std::string&) { runner->on_link(false); };
    ch.on_message = [this](protocol::Message&& m) {
      if (const auto* t = std::get_if<protocol::TargetState>(&m)) runner->on_target(*t);
      if (const auto* c = std::get_if<protocol::Command>(&m)) runner->on_command(*c);
    };
    client = std::make_unique<protocol::LinkClient>(dio, cp, world.clock, protocol::Hello{}, ch);
    runner = std::make_unique<FlightRunner>(platform, *core, *client, rp);
    runner->on_transition([this](int64_t, const mission::Transition& t) {
      std::lock_guard l(gmu);
      transitions.push_back(t.to);
    });
    client->start();
    dthread = std::thread([this] { dio.run(); });
    runner->start();
    EXPECT_TRUE(eventually([&] { return drone_id != 0 && client->connected(); }));
    // The link is up a moment before the runner hears so: a start before that is refused.
    EXPECT_TRUE(eventually([&] { return runner->start_refused().empty(); }))
        << runner->start_refused();
  }
  ~Rig() {
    release();
    camera_on = false;
    runner->stop();
    asio::post(dio, [this] {
      client->stop();
      dguard.reset();
    });
    dthread.join();
    asio::post(gio, [this] {
      server->stop();
      gguard.reset();
    });
    gthread.join();
  }
  void command(uint32_t id, protocol::CommandKind kind) {
    asio::post(gio, [this, id, kind] { server->send(drone_id, protocol::Command{id, kind, ""}); });
  }
  std::optional<protocol::CommandAck> ack(uint32_t id) {
    std::lock_guard l(gmu);
    for (const auto& a : acks) {
      if (a.command_id == id) return a;
    }
    return std::nullopt;
  }
  void release() {
    {
      std::lock_guard g(world.gate_mu);
      world.stall = false;
    }
    world.gate_cv.notify_all();
  }
};

// A platform that stops the runner the moment its mission ends (the simulator does) still
// gets the loop's last transitions: started by the platform itself, killed, stopped at once.
// (The reporter's pass after the loop has ended closes a window of the loop's very last cycle,
// microseconds wide, that this cannot hit on purpose: it passes without that pass too.)
TEST(FlightRunner, TheLastTransitionsAreHandedOverWhenItStopsAtOnce) {
  Rig rig;
  auto& runner = *rig.runner;
  ASSERT_TRUE(runner.start_mission().accepted);
  ASSERT_TRUE(eventually([&] { return runner.state() == mission::State::kTakingOff; }));
  runner.on_command(protocol::Command{7, protocol::CommandKind::kKill, ""});
  ASSERT_TRUE(eventually([&] { return runner.state() == mission::State::kKill; }));
  rig.camera_on = false;
  runner.stop();
  std::lock_guard l(rig.gmu);
  ASSERT_FALSE(rig.transitions.empty());
  EXPECT_EQ(rig.transitions.front(), mission::State::kArmed);
  EXPECT_EQ(rig.transitions.back(), mission::State::kKill);
}

// With pose_at_stamp, each image leaves stamped stamp_offset_s before its camera's stamp, with
// the pose of that instant: between the two poses the control loop read either side of it,
// in proportion, while the drone climbs. Where the loop had not yet read a pose past the
// instant when the image was taken (a loop running late, as under QEMU's tracer), the image
// goes with the newest pose instead, and across a gap of over 100 ms with none: both by design,
// and left out of the comparison.
TEST(FlightRunner, WithPoseAtStampEachImageGoesWithThePoseOfItsInstant) {
  RunnerParams rp = Rig::quick();
  rp.pose_at_stamp = true;
  rp.stamp_offset_s = 0.03;
  Rig rig(rp);
  ASSERT_TRUE(rig.runner->start_mission().accepted);
  // Until the images' poses have climbed a few centimetres.
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard l(rig.gmu);
        return rig.frames.size() >= 60 && rig.frames.back().pose_valid &&
               rig.frames.back().p_world_body.z() < -0.1;
      },
      30s));
  std::vector<protocol::ImageFrame> frames;
  {
    std::lock_guard l(rig.gmu);
    frames = rig.frames;
  }
  std::lock_guard l(rig.world.mu);
  const auto& given = rig.world.poses_given;
  int checked = 0;
  double climbed = 0;
  for (const auto& f : frames) {
    ASSERT_EQ(f.capture_time_ns, rig.world.stamps.at(f.frame_seq) - 30'000'000) << f.frame_seq;
    // The loop's poses either side of the instant; none yet for the first frames.
    auto after = std::find_if(given.begin(), given.end(),
                              [&](const auto& p) { return p.time_ns > f.capture_time_ns; });
    if (after == given.begin() || after == given.end()) continue;
    if (rig.world.newest_pose.at(f.frame_seq) <= f.capture_time_ns) continue;
    auto before = std::prev(after);
    while (before != given.begin() && std::prev(before)->time_ns == before->time_ns) --before;
    if (after->time_ns - before->time_ns > kMaxPoseGapNs) continue;
    ASSERT_TRUE(f.pose_valid) << f.frame_seq;
    const double k = static_cast<double>(f.capture_time_ns - before->time_ns) /
                     static_cast<double>(after->time_ns - before->time_ns);
    const Eigen::Vector3d expected =
        before->p_world_body + k * (after->p_world_body - before->p_world_body);
    EXPECT_LT((f.p_world_body - expected).norm(), 1e-9) << f.frame_seq;
    // The platform's pose of that instant with it (it stands still here).
    EXPECT_TRUE(f.target_pose_valid) << f.frame_seq;
    EXPECT_EQ(f.p_world_target, Eigen::Vector3d(0.3, -0.2, -0.2)) << f.frame_seq;
    climbed = std::max(climbed, -f.p_world_body.z());
    ++checked;
  }
  EXPECT_GT(checked, 40);
  EXPECT_GT(climbed, 0.05) << "the drone did not move: the poses would agree whichever was sent";
}

// A start the drone cannot fly is refused over the link with the reason (before, it was
// acknowledged as queued and the mission dropped it: the drone sat idle and no one said why).
TEST(FlightRunner, AStartTheDroneCannotFlyIsRefusedOverTheLinkSayingWhy) {
  Rig rig;
  auto& runner = *rig.runner;
  const auto refused_with = [&](uint32_t id, const std::string& reason_start) {
    rig.command(id, protocol::CommandKind::kStartMission);
    EXPECT_TRUE(eventually([&] { return rig.ack(id).has_value(); })) << id;
    const auto ack = rig.ack(id);
    ASSERT_TRUE(ack) << id;
    EXPECT_FALSE(ack->accepted) << id;
    EXPECT_EQ(ack->reason.rfind("cannot start: " + reason_start, 0), 0u) << ack->reason;
  };
  {
    std::lock_guard l(rig.world.mu);
    rig.world.pose_lost = true;
  }
  ASSERT_TRUE(eventually([&] {
    return runner.start_refused() == "no fresh mocap pose of the drone";
  })) << runner.start_refused();
  refused_with(1, "no fresh mocap pose of the drone");
  {
    std::lock_guard l(rig.world.mu);
    rig.world.pose_lost = false;
  }
  runner.on_link(false);
  ASSERT_TRUE(eventually([&] {
    return runner.start_refused() == "the ground station link is down";
  })) << runner.start_refused();
  refused_with(2, "the ground station link is down");
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(runner.state(), mission::State::kIdle);
  runner.on_link(true);
  ASSERT_TRUE(eventually([&] { return runner.start_refused().empty(); })) << runner.start_refused();
  rig.command(3, protocol::CommandKind::kStartMission);
  ASSERT_TRUE(eventually([&] { return rig.ack(3).has_value(); }));
  EXPECT_TRUE(rig.ack(3)->accepted) << rig.ack(3)->reason;
  ASSERT_TRUE(eventually([&] { return runner.state() == mission::State::kTakingOff; }));
  refused_with(4, "the mission is under way (");
}

TEST(FlightRunner, FliesAWholeLandingOverTheRealLinkAndObeysAKill) {
  Rig rig;
  auto& runner = *rig.runner;
  auto& world = rig.world;
  // Start, over the link, as an operator would. From here to the landing, every cycle and
  // every transition of the control loop is watched for allocations.
  g_watched = runner.control_thread_id();
  rig.command(1, protocol::CommandKind::kStartMission);
  EXPECT_TRUE(eventually([&] { return runner.state() == mission::State::kLanded; }, 40000ms)) << mission::name(runner.state());
  g_watched = std::thread::id{};
  EXPECT_EQ(g_watched_allocations.load(), 0u) << "the control loop allocated";
  // Under QEMU, whose floating point is emulated in software, the 200 Hz loop of the ARM build
  // runs at 120 to 180 Hz on this project's 2-core machines (the flight core's checks of its
  // inputs cost a third of that loss); the landing and the kill are what this test checks there.
  // The host holds 200 Hz.
#ifdef ALIGHT_TEST_UNDER_EMULATOR
  constexpr uint64_t kMinCycles = 500;
  constexpr float kMinRateHz = 80.f;
#else
  constexpr uint64_t kMinCycles = 1000;
  constexpr float kMinRateHz = 150.f;
#endif
  EXPECT_GT(runner.loop_stats().cycles, kMinCycles);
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
    std::lock_guard l(rig.gmu);
    ASSERT_FALSE(rig.acks.empty());
    EXPECT_TRUE(rig.acks.front().accepted);
    bool saw_landed = false;
    for (const auto& t : rig.telemetry) saw_landed = saw_landed || t.phase_name == "Landed";
    EXPECT_TRUE(saw_landed);
    const auto& last = rig.telemetry.back();
    EXPECT_GT(last.loop_rate_hz, kMinRateHz);
    EXPECT_FLOAT_EQ(last.battery_v, 12.0f);  // the status line's battery comes from here
    EXPECT_FLOAT_EQ(last.battery_fraction, 0.9f);
  }
  EXPECT_GT(runner.frames_sent(), 100u);

  // The kill path: the motors are stopped from the link's thread and the kill acknowledged,
  // whatever the mission is doing (here, landed: the path must still answer).
  const int disarms_before = [&] {
    std::lock_guard l(world.mu);
    return world.disarms;
  }();
  rig.command(3, protocol::CommandKind::kKill);
  EXPECT_TRUE(eventually([&] { return rig.ack(3).has_value(); }));
  {
    std::lock_guard l(world.mu);
    EXPECT_GT(world.disarms, disarms_before);
    EXPECT_EQ(world.cmd, (std::array<double, 4>{}));
  }
  const auto stats = runner.loop_stats();
  std::printf("loop: %.1f Hz, jitter p50 %.0f us p99 %.0f us max %.0f us, %llu overruns\n", stats.achieved_rate_hz,
              stats.jitter_p50_ns / 1e3, stats.jitter_p99_ns / 1e3, stats.jitter_max_ns / 1e3,
              static_cast<unsigned long long>(stats.overruns));
}

// The loop is held inside one cycle (an IMU read that does not return: the worst overrun) with
// the motors spinning. A kill must stop them and be acknowledged while it is still stuck, and
// once the loop comes back it must not spin them again.
TEST(FlightRunner, AKillStopsTheMotorsWhileTheControlLoopIsStuckInAnOverrun) {
  Rig rig;
  auto& world = rig.world;
  rig.command(1, protocol::CommandKind::kStartMission);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard l(world.mu);
    return world.armed && world.cmd != std::array<double, 4>{} && world.plant.p.z() < -0.3;
  }, 20000ms)) << "never took off";
  {
    std::lock_guard g(world.gate_mu);
    world.stall = true;
  }
  ASSERT_TRUE(eventually([&] {
    std::lock_guard g(world.gate_mu);
    return world.stalled;
  }));
  const auto cycles_stuck = rig.runner->loop_stats().cycles;
  const auto t0 = std::chrono::steady_clock::now();
  rig.command(7, protocol::CommandKind::kKill);
  ASSERT_TRUE(eventually([&] { return rig.ack(7).has_value(); }, 2000ms)) << "no acknowledgement while the loop is stuck";
  const double ack_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(rig.ack(7)->accepted);
  {
    std::lock_guard l(world.mu);
    EXPECT_FALSE(world.armed);
    EXPECT_EQ(world.cmd, (std::array<double, 4>{})) << "the motors still turn";
  }
  {
    std::lock_guard g(world.gate_mu);
    EXPECT_TRUE(world.stalled) << "the loop moved: this did not test a stuck loop";
  }
  EXPECT_EQ(rig.runner->loop_stats().cycles, cycles_stuck);
  std::printf("kill acknowledged %.1f ms after it was sent, with the control loop stuck\n", ack_ms);

  std::this_thread::sleep_for(100ms);  // twenty periods of 5 ms missed
  rig.release();
  EXPECT_TRUE(eventually([&] { return rig.runner->state() == mission::State::kKill; }));
  // The overrun is counted when the loop next waits, a moment after the stuck cycle ends.
  EXPECT_TRUE(eventually([&] { return rig.runner->loop_stats().overruns > 0; })) << "the stuck cycle was not an overrun";
  std::this_thread::sleep_for(100ms);
  {
    std::lock_guard l(world.mu);
    EXPECT_FALSE(world.armed) << "the loop re-armed after the kill";
    EXPECT_EQ(world.cmd, (std::array<double, 4>{}));
  }
  // Nothing flies again in this run, and the operator is told why.
  rig.command(8, protocol::CommandKind::kStartMission);
  ASSERT_TRUE(eventually([&] { return rig.ack(8).has_value(); }));
  EXPECT_FALSE(rig.ack(8)->accepted);
  EXPECT_EQ(rig.ack(8)->reason, "the motors were killed: restart drone_app to fly again");
}

}  // namespace
}  // namespace alight::drone_app
