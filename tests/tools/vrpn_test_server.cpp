// A VRPN server for tests: serves the named bodies moving on known paths (body i circles at
// radius 1 + i around (0, 2i, -1) at 0.5 rad/s, yawing with its path), through MocapFeed at
// the given rate, until SIGINT/SIGTERM. Prints "port N" once listening.
#include <CLI/CLI.hpp>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "protocol/vrpn/mocap_feed.hpp"
#include "protocol/vrpn/mocap_server.hpp"

int main(int argc, char** argv) {
  using namespace alight::protocol::vrpn;
  CLI::App app{"VRPN test server"};
  MocapServerParams params;
  params.port = 0;
  FeedParams feed;
  feed.position_noise_m = 0;
  feed.angle_noise_rad = 0;
  app.add_option("--port", params.port, "port (0: any free one)");
  app.add_option("--body", params.trackers, "tracker names")->required();
  app.add_option("--rate", feed.rate_hz, "samples per second");
  CLI11_PARSE(app, argc, argv);

  boost::asio::io_context io;
  MocapServer server(io, params);
  if (const auto ec = server.start()) {
    std::fprintf(stderr, "cannot start: %s\n", ec.message().c_str());
    return 1;
  }
  std::printf("port %u\n", server.port());
  std::fflush(stdout);
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    std::vector<MocapFeed> feeds(params.trackers.size(), MocapFeed(feed));
    const auto start = std::chrono::steady_clock::now();
    while (!stop) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      for (size_t i = 0; i < params.trackers.size(); ++i) {
        const double r = 1.0 + static_cast<double>(i), a = 0.5 * t;
        const Eigen::Vector3d p(r * std::cos(a), 2.0 * static_cast<double>(i) + r * std::sin(a), -1.0);
        const Eigen::Quaterniond q(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
        if (const auto s = feeds[i].step(t, p, q)) server.publish(params.trackers[i], 0, s->p, s->q, std::nullopt, t);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int) {
    server.stop();
    io.stop();
  });
  io.run();
  stop = true;
  publisher.join();
  return 0;
}
