// The real ground_station binary, fed over loopback TCP by a test drone: frames of the eArUco
// on a platform moving at 0.2 m/s, rendered with 1 px blur and noise, sent at 60 Hz with the
// drone's exact pose. Every frame must be answered or counted as dropped, and the N-step
// predictions must track the platform. Then the same station flooded with frames far faster
// than it can answer them, on a signed link, while a console kills the drone again and again.
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <fstream>
#include <mutex>
#include <map>
#include <numeric>
#include <random>
#include <regex>
#include <thread>

#include "common/quaternion.hpp"
#include "child_process.hpp"
#include "eventually.hpp"
#include "protocol/auth.hpp"
#include "protocol/link/link_client.hpp"
#include "sim/marker_renderer.hpp"

namespace alight {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;

using alight::testing::read_file;
using alight::testing::spawn;

TEST(PipelineLoopback, MovingPlatformIsTrackedAndEveryFrameAccountedFor) {
  const std::string log = std::string(ALIGHT_TEST_OUTPUT_DIR) + "/pipeline_ground_station.log";
  const int port = 30000 + static_cast<int>(getpid() % 20000);
  const pid_t gs = spawn({std::string(ALIGHT_BIN_DIR) + "/ground_station", "--set", "link.bind_address=127.0.0.1",
                          "--set", "link.port=" + std::to_string(port), "--set", "mocap.enabled=false", "--log-file",
                          log + ".spdlog"},
                         log);
  for (int i = 0; i < 200 && read_file(log).find("listening") == std::string::npos; ++i) std::this_thread::sleep_for(10ms);

  std::mutex mu;
  std::map<uint32_t, protocol::TargetState> answers;
  common::SteadyClock clock;
  asio::io_context io;
  auto guard = asio::make_work_guard(io);
  protocol::ClientParams cp;
  cp.port = static_cast<uint16_t>(port);
  protocol::LinkClient::Handlers h;
  h.on_message = [&](protocol::Message&& m) {
    if (auto* t = std::get_if<protocol::TargetState>(&m)) {
      std::lock_guard lock(mu);
      answers[t->frame_seq] = *t;
    }
  };
  protocol::Hello hello;
  hello.drone_id = "pipeline-test";
  protocol::LinkClient client(io, cp, clock, hello, h);
  client.start();
  std::thread net([&] { io.run(); });
  for (int i = 0; i < 300 && !client.connected(); ++i) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(client.connected());

  // The platform moves along x at 0.2 m/s with heading 0.4 rad; the drone flies 1.4 m above it
  // (above the 1.15 m switch: the outer marker) with a small offset, yawed, as a tracking
  // drone would.
  const common::CameraModel cam;
  const sim::MarkerRenderer renderer(cam, common::default_earuco_layout());
  common::CameraExtrinsics ext;
  ext.q_body_cam = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  ext.t_body_cam = Eigen::Vector3d(0, 0, 0.02);
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
  T_body_cam.linear() = ext.q_body_cam.toRotationMatrix();
  T_body_cam.translation() = ext.t_body_cam;
  auto target_at = [](double t) { return Eigen::Vector3d(-0.8 + 0.2 * t, 0.3, -0.2); };
  const double psi = 0.4;
  sim::RenderOptions opt;
  opt.blur_sigma_px = 1;
  opt.noise_sigma = 3;
  std::mt19937 rng(1);
  constexpr int kFrames = 600;
  const auto period = std::chrono::microseconds(16667);
  auto next = std::chrono::steady_clock::now();
  for (int k = 0; k < kFrames; ++k) {
    const double t = k / 60.0;
    Eigen::Isometry3d T_world_target = Eigen::Isometry3d::Identity();
    T_world_target.linear().col(0) = Eigen::Vector3d(std::cos(psi), std::sin(psi), 0);
    T_world_target.linear().col(2) = Eigen::Vector3d(0, 0, -1);
    T_world_target.linear().col(1) = T_world_target.linear().col(2).cross(T_world_target.linear().col(0));
    T_world_target.translation() = target_at(t);
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.linear() = common::from_yaw(0.1 * std::sin(t)).toRotationMatrix();
    T_world_body.translation() = target_at(t) + Eigen::Vector3d(0.05 * std::sin(0.7 * t), 0.04, -1.4);
    const cv::Mat img = renderer.render((T_world_body * T_body_cam).inverse() * T_world_target, opt, rng);
    protocol::ImageFrame f;
    f.capture_time_ns = 1'000'000'000LL + static_cast<int64_t>(k) * 16'666'667;
    f.frame_seq = static_cast<uint32_t>(k);
    f.width = 320;
    f.height = 240;
    f.format = protocol::PixelFormat::kGray8;
    f.pixels.assign(img.data, img.data + img.total());
    f.pose_valid = true;
    f.p_world_body = T_world_body.translation();
    f.q_world_body = Eigen::Quaterniond(T_world_body.linear());
    client.post(std::move(f));
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(500ms);
  kill(gs, SIGINT);
  int status = 0;
  waitpid(gs, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  asio::post(io, [&] {
    client.stop();
    guard.reset();
  });
  net.join();

  const std::string text = read_file(log);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(stopped after (\d+) frames: (\d+) answered, (\d+) dropped)"))) << text;
  const int received = std::stoi(m[1]), answered = std::stoi(m[2]), dropped = std::stoi(m[3]);
  std::printf("sent %d, received %d, answered %d, dropped %d, answers back %zu\n", kFrames, received, answered, dropped,
              answers.size());
  EXPECT_EQ(received, answered + dropped);
  EXPECT_EQ(static_cast<size_t>(answered), answers.size());
  EXPECT_GE(received, kFrames - 10);  // the drone's own link is latest-wins too

  // Tracking: the prediction leads the capture by prediction_horizon_s; compare it with the
  // platform's true position at that time, over the last 4 s (the paper's R = 0.49 m^2 makes
  // the filter converge in seconds).
  std::vector<double> err;
  int detected = 0;
  for (const auto& [seq, a] : answers) {
    detected += a.detected;
    const double t = seq / 60.0;
    if (t < 6 || !a.filter_valid) continue;
    const Eigen::Vector3d truth = target_at(t + a.prediction_horizon_s);
    err.push_back((a.predicted.head<2>() - truth.head<2>()).norm());
  }
  ASSERT_GT(err.size(), 150u);
  std::sort(err.begin(), err.end());
  const double med = err[err.size() / 2], p95 = err[err.size() * 95 / 100];
  std::printf("detected %d of %zu; prediction error over the last 4 s: median %.1f cm, p95 %.1f cm\n", detected,
              answers.size(), 100 * med, 100 * p95);
  EXPECT_GE(detected, static_cast<int>(0.95 * answers.size()));
  // The paper reports a mean prediction error of 0.18 m in x and -0.06 m in y for its flights;
  // with exact drone poses and 1 px blur we hold it to a tenth of that.
  EXPECT_LT(med, 0.03);
  EXPECT_LT(p95, 0.06);
}

// Kill under load: a drone that sends frames as fast as its link takes them (several times what
// the station's pipeline can answer, so that it drops most of them), and a console that sends
// a kill every 50 ms through the station. Each kill must reach the drone and its
// acknowledgement come back to the console, however busy the station is with frames; and the
// scripts' `ground_station command kill` must get its answer too.
TEST(PipelineLoopback, KillsGetThroughWhileTheStationIsSaturatedWithFrames) {
  const std::string out = std::string(ALIGHT_TEST_OUTPUT_DIR);
  const std::string log = out + "/kill_under_load_ground_station.log";
  const std::string key_file = out + "/kill_under_load.key";
  std::remove(key_file.c_str());
  ASSERT_EQ(protocol::auth::create_key_file(key_file), "");
  protocol::auth::Key key;
  ASSERT_EQ(protocol::auth::load_key_file(key_file, key), "");
  const int port = 30000 + static_cast<int>((getpid() + 7919) % 20000);
  const std::string gs_bin = std::string(ALIGHT_BIN_DIR) + "/ground_station";
  const pid_t gs = spawn({gs_bin, "--set", "link.bind_address=127.0.0.1", "--set", "link.port=" + std::to_string(port), "--set",
                          "mocap.enabled=false", "--key", key_file},
                         log);
  for (int i = 0; i < 200 && read_file(log).find("listening") == std::string::npos; ++i) std::this_thread::sleep_for(10ms);

  common::SteadyClock clock;
  asio::io_context io;
  auto guard = asio::make_work_guard(io);
  protocol::ClientParams cp;
  cp.port = static_cast<uint16_t>(port);

  // The drone: acknowledges each kill at once, as FlightRunner's kill path does, and notes when.
  std::mutex mu;
  // The station sends each command under an id of its own: at the drone, kills are told
  // apart by their order of arrival.
  std::vector<int64_t> kill_at_drone_ns;
  std::map<uint32_t, int64_t> ack_at_console_ns, sent_ns;
  std::atomic<uint64_t> answers{0};
  protocol::LinkClient* drone_ptr = nullptr;
  protocol::LinkClient::Handlers dh;
  dh.on_message = [&](protocol::Message&& m) {
    if (std::holds_alternative<protocol::TargetState>(m)) ++answers;
    if (const auto* c = std::get_if<protocol::Command>(&m)) {
      {
        std::lock_guard l(mu);
        kill_at_drone_ns.push_back(clock.now().count());
      }
      drone_ptr->send(protocol::CommandAck{c->command_id, c->kind, true, "motors stopped"});
    }
  };
  protocol::Hello dhello;
  dhello.drone_id = "flooder";
  protocol::LinkClient drone(io, cp, clock, dhello, dh);
  drone_ptr = &drone;
  drone.set_key(key);

  protocol::LinkClient::Handlers ch;
  ch.on_message = [&](protocol::Message&& m) {
    if (const auto* a = std::get_if<protocol::CommandAck>(&m)) {
      std::lock_guard l(mu);
      ack_at_console_ns.emplace(a->command_id, clock.now().count());
    }
  };
  protocol::Hello chello;
  chello.role = protocol::Role::kConsole;
  protocol::LinkClient console(io, cp, clock, chello, ch);
  console.set_key(key);
  drone.start();
  console.start();
  std::thread net([&] { io.run(); });
  for (int i = 0; i < 300 && !(drone.connected() && console.connected()); ++i) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(drone.connected() && console.connected());

  const common::CameraModel cam;
  const sim::MarkerRenderer renderer(cam, common::default_earuco_layout());
  Eigen::Isometry3d T_cam_target = Eigen::Isometry3d::Identity();
  T_cam_target.translation() = Eigen::Vector3d(0.05, 0.02, 1.2);
  sim::RenderOptions opt;
  opt.noise_sigma = 3;
  std::mt19937 rng(2);
  const cv::Mat img = renderer.render(T_cam_target, opt, rng);
  std::atomic<bool> flooding{true};
  std::atomic<uint32_t> posted{0};
  const auto flood_start = std::chrono::steady_clock::now();
  std::thread flood([&] {
    while (flooding) {
      protocol::ImageFrame f;
      f.capture_time_ns = clock.now().count();
      f.frame_seq = posted++;
      f.width = img.cols;
      f.height = img.rows;
      f.format = protocol::PixelFormat::kGray8;
      f.pixels.assign(img.data, img.data + img.total());
      f.pose_valid = true;
      f.p_world_body = Eigen::Vector3d(0, 0, -1.4);
      drone.post(std::move(f));
      // The link keeps one image waiting behind the one being written, the newest: posting
      // faster only replaces it. This pace keeps that slot full.
      std::this_thread::sleep_for(200us);
    }
  });
  std::this_thread::sleep_for(1s);  // the pipeline fills up first
  constexpr uint32_t kKills = 40;
  for (uint32_t i = 1; i <= kKills; ++i) {
    {
      std::lock_guard l(mu);
      sent_ns[i] = clock.now().count();
    }
    asio::post(io, [&, i] { console.send(protocol::Command{i, protocol::CommandKind::kKill, "flooder"}); });
    std::this_thread::sleep_for(50ms);
  }
  const bool all_acked = alight::testing::eventually([&] {
    std::lock_guard l(mu);
    return ack_at_console_ns.size() == kKills;
  });
  // And the scripts' way, under the same load.
  const std::string cmd_out = out + "/kill_under_load_command.txt";
  const pid_t cmd = spawn({gs_bin, "command", "kill", "--drone", "flooder", "--server", "127.0.0.1:" + std::to_string(port),
                           "--key", key_file, "--timeout", "10"},
                          cmd_out);
  int cmd_status = 0;
  waitpid(cmd, &cmd_status, 0);
  flooding = false;
  flood.join();
  const double flood_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - flood_start).count();
  const uint64_t frames_posted = posted;
  std::this_thread::sleep_for(300ms);
  kill(gs, SIGINT);
  int status = 0;
  waitpid(gs, &status, 0);
  asio::post(io, [&] {
    drone.stop();
    console.stop();
    guard.reset();
  });
  net.join();

  EXPECT_TRUE(all_acked);
  EXPECT_TRUE(WIFEXITED(cmd_status) && WEXITSTATUS(cmd_status) == 0) << read_file(cmd_out);
  EXPECT_NE(read_file(cmd_out).find("kill accepted: motors stopped"), std::string::npos) << read_file(cmd_out);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string text = read_file(log);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(stopped after (\d+) frames: (\d+) answered, (\d+) dropped)"))) << text;
  const int received = std::stoi(m[1]), answered = std::stoi(m[2]), dropped = std::stoi(m[3]);
  std::vector<double> to_drone_ms, round_trip_ms;
  {
    std::lock_guard l(mu);
    for (uint32_t i = 1; i <= kKills; ++i) {
      if (kill_at_drone_ns.size() >= i) to_drone_ms.push_back((kill_at_drone_ns[i - 1] - sent_ns[i]) / 1e6);
      if (ack_at_console_ns.count(i)) round_trip_ms.push_back((ack_at_console_ns[i] - sent_ns[i]) / 1e6);
    }
  }
  ASSERT_EQ(to_drone_ms.size(), kKills) << "kills lost on the way to the drone";
  ASSERT_EQ(round_trip_ms.size(), kKills) << "acknowledgements lost on the way back";
  std::sort(to_drone_ms.begin(), to_drone_ms.end());
  std::sort(round_trip_ms.begin(), round_trip_ms.end());
  std::printf("frames over %.1f s: %llu posted, %d received (%.0f/s), %d answered (%.0f/s), %d dropped by the pipeline "
              "(newest wins)\n",
              flood_s, static_cast<unsigned long long>(frames_posted), received, received / flood_s, answered,
              answered / flood_s, dropped);
  std::printf("kill console -> drone: p50 %.2f ms, max %.2f ms; acknowledged back: p50 %.2f ms, max %.2f ms (%u kills)\n",
              to_drone_ms[kKills / 2], to_drone_ms.back(), round_trip_ms[kKills / 2], round_trip_ms.back(), kKills);
  EXPECT_EQ(text.find("dropped a "), std::string::npos) << "the signed link dropped a message unverified";
  // Saturated: the pipeline dropped frames because it could not keep up.
  EXPECT_GT(dropped, answered / 4) << "the station was not saturated: this did not test a kill under load";
  // A kill waits for no frame: far under one frame's handling time would be the ideal, but on a
  // shared 2-core machine the bound is what a human would call immediate.
  EXPECT_LT(round_trip_ms.back(), 250.0);
}

}  // namespace
}  // namespace alight
