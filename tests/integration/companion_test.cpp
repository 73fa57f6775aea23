// The companion computer's flight application on real sockets: a camera thread streaming to a
// loopback ground station that answers each image, and a stand-in autopilot on UDP that streams
// PX4's pose messages, answers TIMESYNC and reads the LANDING_TARGETs that come back. Each image
// must carry the autopilot's pose of its instant, and each answer must reach the autopilot in
// the form configured, with the pose its image was sent with.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <map>
#include <mutex>
#include <thread>

#include "drone_app/platform/companion/autopilot_pose_input.hpp"
#include "drone_app/platform/companion/companion_runner.hpp"
#include "eventually.hpp"
#include "fake_autopilot.hpp"
#include "protocol/link/link_server.hpp"

namespace alight::drone_app::companion {
namespace {

namespace asio = boost::asio;
namespace mav = protocol::mavlink;
using alight::testing::eventually;
using alight::testing::FakeAutopilot;
using namespace std::chrono_literals;

// The autopilot's flight: 2 m/s north at 1.5 m, turning at 0.5 rad/s, as a function of its
// boot time.
Eigen::Vector3d position_at(int64_t boot_ns) { return {2.0 * boot_ns * 1e-9, -0.25, -1.5}; }
Eigen::Quaterniond attitude_at(int64_t boot_ns) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * boot_ns * 1e-9, Eigen::Vector3d::UnitZ()));
}

// A camera of 30 frames a second whose images are stamped 5 ms before they are handed over.
struct FakeCamera final : hal::Camera {
  common::SteadyClock& clock;
  std::atomic<bool> stopping{false};
  uint32_t seq = 0;
  explicit FakeCamera(common::SteadyClock& c) : clock(c) {}
  std::optional<hal::CameraImage> next_frame() override {
    std::this_thread::sleep_for(33ms);
    if (stopping) return std::nullopt;
    hal::CameraImage img;
    img.capture_time_ns = clock.now().count() - 5'000'000;
    img.frame_seq = seq++;
    img.width = 64;
    img.height = 48;
    img.gray.assign(64 * 48, 128);
    return img;
  }
};

// The ground station: each image answered with a target 1 m ahead of the drone at the
// ground's height, and every image and acknowledgement kept.
struct Rig {
  common::SteadyClock clock;
  FakeAutopilot autopilot{clock, [](int64_t boot_ns) {
                            return std::pair{position_at(boot_ns), attitude_at(boot_ns)};
                          }};
  FakeCamera camera{clock};
  asio::io_context gio, dio;
  asio::executor_work_guard<asio::io_context::executor_type> gguard = asio::make_work_guard(gio);
  asio::executor_work_guard<asio::io_context::executor_type> dguard = asio::make_work_guard(dio);
  std::unique_ptr<protocol::LinkServer> server;
  std::atomic<protocol::SessionId> session{0};
  std::mutex gmu;
  std::map<int64_t, protocol::ImageFrame> frames;  // by stamp
  std::vector<protocol::CommandAck> acks;
  std::thread gthread, dthread;
  std::unique_ptr<mav::MavlinkPort> port;
  std::unique_ptr<protocol::LinkClient> client;
  std::unique_ptr<CompanionRunner> runner;
  std::unique_ptr<AutopilotPoseInput> input;

  // streaming: whether the autopilot streams from the start; answer_requests as FakeAutopilot's.
  explicit Rig(mav::Flavour flavour, const CompanionParams& params = {}, bool streaming = true,
               std::optional<uint8_t> answer_requests = std::nullopt) {
    autopilot.streaming = streaming;
    autopilot.answer_requests = answer_requests;
    protocol::LinkServer::Handlers sh;
    sh.on_connected = [this](protocol::SessionId id, const protocol::Hello&) { session = id; };
    sh.on_message = [this](protocol::SessionId id, protocol::Message&& m) {
      if (const auto* f = std::get_if<protocol::ImageFrame>(&m)) {
        {
          std::lock_guard l(gmu);
          frames[f->capture_time_ns] = *f;
        }
        protocol::TargetState t;
        t.capture_time_ns = f->capture_time_ns;
        t.frame_seq = f->frame_seq;
        t.detected = f->pose_valid;
        t.filter_valid = f->pose_valid;
        t.predicted.head<4>() =
            Eigen::Vector4d(f->p_world_body.x() + 1, f->p_world_body.y(), 0, 0.3);
        server->send(id, t);
      } else if (const auto* a = std::get_if<protocol::CommandAck>(&m)) {
        std::lock_guard l(gmu);
        acks.push_back(*a);
      }
    };
    protocol::ServerParams sp;
    sp.bind_address = "127.0.0.1";
    sp.port = 0;
    server = std::make_unique<protocol::LinkServer>(
        gio, sp, clock,
        protocol::Hello{protocol::Role::kGroundStation, protocol::kProtocolVersion, "", "", "test"},
        sh);
    EXPECT_FALSE(server->start());
    gthread = std::thread([this] { gio.run(); });

    mav::LinkConfig lc;
    lc.target.flavour = flavour;
    port = std::make_unique<mav::MavlinkPort>(dio, lc, clock);
    protocol::ClientParams cp;
    cp.port = server->port();
    protocol::LinkClient::Handlers ch;
    ch.on_message = [this](protocol::Message&& m) {
      if (const auto* t = std::get_if<protocol::TargetState>(&m)) runner->on_answer(*t);
      if (const auto* c = std::get_if<protocol::Command>(&m)) runner->on_command(*c);
    };
    client = std::make_unique<protocol::LinkClient>(dio, cp, clock, protocol::Hello{}, ch);
    runner = std::make_unique<CompanionRunner>(camera, *client, *port, params);
    mav::AutopilotPoseConfig pc;
    pc.request_every_s = 0.3;
    input = std::make_unique<AutopilotPoseInput>(
        dio, *port, clock, pc, 1, [this](const hal::PoseSample& s) { runner->on_pose(s); }, true);
    EXPECT_FALSE(port->start(mav::UdpAddress{"127.0.0.1", autopilot.port()}));
    client->start();
    runner->start();
    input->start();
    dthread = std::thread([this] { dio.run(); });
    EXPECT_TRUE(eventually([&] { return session != 0 && client->connected(); }));
  }
  ~Rig() {
    camera.stopping = true;
    runner->stop();
    asio::post(dio, [this] {
      client->stop();
      input->stop();
      port->stop();
    });
    dguard.reset();
    dthread.join();
    asio::post(gio, [this] { server->stop(); });
    gguard.reset();
    gthread.join();
  }
  // The image a LANDING_TARGET's time_usec stamps (the microsecond of its stamp); gmu held.
  const protocol::ImageFrame* frame_of(uint64_t time_usec) const {
    const auto it = frames.lower_bound(static_cast<int64_t>(time_usec) * 1000);
    return it != frames.end() && it->first / 1000 == static_cast<int64_t>(time_usec) ? &it->second
                                                                                     : nullptr;
  }
  size_t targets() {
    std::lock_guard l(autopilot.mu);
    return autopilot.targets.size();
  }
};

TEST(Companion, EachImageCarriesTheAutopilotsPoseOfItsInstantAndEachAnswerReachesPx4) {
  Rig rig(mav::Flavour::kPx4);
  // Once TIMESYNC has given the autopilot's clock, 20 targets more.
  ASSERT_TRUE(eventually([&] { return rig.port->link().autopilot_clock().valid(); }));
  const size_t before = rig.targets();
  ASSERT_TRUE(eventually([&] { return rig.targets() >= before + 20; }, 10s));
  std::lock_guard g(rig.gmu);
  std::lock_guard a(rig.autopilot.mu);
  size_t checked = 0;
  for (size_t i = before; i < rig.autopilot.targets.size(); ++i) {
    const auto& t = rig.autopilot.targets[i];
    // Stamped with its image's instant on the companion's clock (PX4 turns it into its own
    // through the TIMESYNC it runs with the companion).
    const auto* found = rig.frame_of(t.time_usec);
    ASSERT_TRUE(found) << t.time_usec;
    const auto& frame = *found;
    ASSERT_TRUE(frame.pose_valid);
    // The image's pose is the autopilot's of the image's instant.
    const int64_t boot = frame.capture_time_ns - rig.autopilot.boot0_ns;
    EXPECT_LT((frame.p_world_body - position_at(boot)).norm(), 0.01)
        << frame.p_world_body.transpose();
    EXPECT_LT(frame.q_world_body.angularDistance(attitude_at(boot)), 0.01);
    // And the target is the answer's prediction, in the local frame.
    EXPECT_EQ(t.frame, 1);  // MAV_FRAME_LOCAL_NED
    EXPECT_EQ(t.position_valid, 1);
    EXPECT_NEAR(t.x, frame.p_world_body.x() + 1, 1e-5);
    EXPECT_NEAR(t.y, frame.p_world_body.y(), 1e-5);
    EXPECT_NEAR(t.z, 0, 1e-6);
    ++checked;
  }
  EXPECT_GE(checked, 20u);
  EXPECT_GT(rig.autopilot.heartbeats, 0);
  EXPECT_EQ(rig.runner->stats().answers_unmatched, 0u);
}

TEST(Companion, ArduPilotsVectorIsMadeWithThePoseTheImageWasSentWith) {
  CompanionParams p;
  p.t_body_cam = Eigen::Vector3d(0.1, 0, 0.05);
  Rig rig(mav::Flavour::kArduPilot, p);
  ASSERT_TRUE(eventually([&] { return rig.targets() >= 10; }, 10s));
  std::lock_guard g(rig.gmu);
  std::lock_guard a(rig.autopilot.mu);
  for (const auto& t : rig.autopilot.targets) {
    const auto* found = rig.frame_of(t.time_usec);
    ASSERT_TRUE(found) << t.time_usec;
    const auto& frame = *found;
    const Eigen::Vector3d target(frame.p_world_body.x() + 1, frame.p_world_body.y(), 0);
    const Eigen::Vector3d camera = frame.p_world_body + frame.q_world_body * p.t_body_cam;
    const Eigen::Vector3d r = frame.q_world_body.conjugate() * (target - camera);
    EXPECT_EQ(t.frame, 12);  // MAV_FRAME_BODY_FRD
    EXPECT_NEAR(t.x, r.x(), 1e-4);
    EXPECT_NEAR(t.y, r.y(), 1e-4);
    EXPECT_NEAR(t.z, r.z(), 1e-4);
    EXPECT_NEAR(t.distance, r.norm(), 1e-4);
  }
}

TEST(Companion, WithoutTheAutopilotsPoseImagesGoUnposedAndNothingIsSentOnThem) {
  Rig rig(mav::Flavour::kPx4);
  ASSERT_TRUE(eventually([&] { return rig.targets() >= 5; }, 10s));
  rig.autopilot.streaming = false;
  // Past the pose's freshness (0.1 s), the images go without one; the station's answers to
  // them detect nothing, and no LANDING_TARGET follows.
  std::this_thread::sleep_for(300ms);
  const size_t stopped_at = rig.targets();
  const auto frames_before = rig.runner->stats().frames_without_pose;
  ASSERT_TRUE(
      eventually([&] { return rig.runner->stats().frames_without_pose >= frames_before + 10; }));
  EXPECT_EQ(rig.targets(), stopped_at);
  EXPECT_EQ(rig.port->link().stats().landing_targets, stopped_at);
  EXPECT_GE(rig.port->link().stats().answers_without_target, 10u);
}

TEST(Companion, CommandsAreRefusedWithTheReasonAndUnknownAnswersCounted) {
  Rig rig(mav::Flavour::kPx4);
  protocol::Command kill;
  kill.command_id = 7;
  kill.kind = protocol::CommandKind::kKill;
  rig.server->post(rig.session, kill);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard l(rig.gmu);
    return !rig.acks.empty();
  }));
  {
    std::lock_guard l(rig.gmu);
    EXPECT_EQ(rig.acks[0].command_id, 7u);
    EXPECT_FALSE(rig.acks[0].accepted);
    EXPECT_NE(rig.acks[0].reason.find("the autopilot lands"), std::string::npos)
        << rig.acks[0].reason;
  }
  // An answer to no image of ours (another drone's, or one long gone): counted, not sent.
  protocol::TargetState stray;
  stray.capture_time_ns = 12345;
  stray.detected = stray.filter_valid = true;
  rig.server->post(rig.session, stray);
  EXPECT_TRUE(eventually([&] { return rig.runner->stats().answers_unmatched == 1; }));
}

TEST(Companion, AnAutopilotThatStreamsOnlyWhenAskedIsAskedAndThenPosesCome) {
  Rig rig(mav::Flavour::kPx4, {}, false, uint8_t{0});
  ASSERT_TRUE(eventually([&] { return rig.targets() >= 5; }, 10s));
  std::lock_guard a(rig.autopilot.mu);
  ASSERT_GE(rig.autopilot.commands.size(), 2u);
  EXPECT_EQ(rig.autopilot.commands[0].command, 511);
  EXPECT_EQ(rig.autopilot.commands[0].param[0], 32.0f);
  EXPECT_EQ(rig.autopilot.commands[1].param[0], 31.0f);
  EXPECT_EQ(rig.input->pose().stats().streams_accepted, rig.autopilot.commands.size());
}

TEST(Companion, AnAutopilotThatRefusesToStreamIsAskedOnceAndItsAnswerKept) {
  Rig rig(mav::Flavour::kPx4, {}, false, uint8_t{3});  // MAV_RESULT_UNSUPPORTED
  ASSERT_TRUE(eventually([&] { return !rig.input->pose().refusal().empty(); }, 10s));
  EXPECT_EQ(rig.input->pose().refusal(), "MAV_RESULT_UNSUPPORTED");
  std::this_thread::sleep_for(1s);  // three request intervals
  std::lock_guard a(rig.autopilot.mu);
  EXPECT_EQ(rig.autopilot.commands.size(), 2u);
  EXPECT_TRUE(rig.autopilot.targets.empty());
}

}  // namespace
}  // namespace alight::drone_app::companion
