// The real ground_station binary, fed over loopback TCP by a test drone: frames of the eArUco
// on a platform moving at 0.2 m/s, rendered with 1 px blur and noise, sent at 60 Hz with the
// drone's exact pose. Every frame must be answered or counted as dropped, and the N-step
// predictions must track the platform.
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <fstream>
#include <mutex>
#include <map>
#include <random>
#include <regex>
#include <thread>

#include "common/quaternion.hpp"
#include "protocol/link/link_client.hpp"
#include "sim/marker_renderer.hpp"

extern char** environ;

namespace alight {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;

pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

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

}  // namespace
}  // namespace alight
