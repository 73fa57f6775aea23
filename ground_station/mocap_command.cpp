#include "ground_station/mocap_command.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <cstdio>
#include <deque>

#include "common/config.hpp"
#include "common/service_loop.hpp"
#include "ground_station/vision/target_measurement.hpp"
#include "protocol/link/link_params.hpp"
#include "protocol/mavlink/mavlink_params.hpp"
#include "protocol/vrpn/mocap_client.hpp"
#include "protocol/vrpn/mocap_params.hpp"

namespace alight::ground_station {

int run_mocap_command(const common::CommonOptions& common, const MocapCommandOptions& o) {
  auto cfg = common::Config::from_file(common.config_file);
  std::vector<std::string> overrides = common.overrides;
  if (!o.server.empty()) overrides.push_back("mocap.server=" + o.server);
  if (!o.mode.empty()) overrides.push_back("mocap.mode=" + o.mode);
  if (!o.frame.empty()) overrides.push_back("mocap.frame=" + o.frame);
  cfg.add_overrides(overrides);
  const auto mocap = cfg.get(protocol::vrpn::mocap_param_table());
  // Read so that the file's other sections are checked too.
  cfg.get(protocol::server_param_table());
  cfg.get(common::camera_param_table());
  cfg.get(protocol::mavlink::mavlink_param_table());
  cfg.check_all_used();

  std::vector<protocol::vrpn::BodySpec> bodies;
  for (const auto& b : o.bodies) {
    const auto spec = protocol::vrpn::parse_body_spec(b);
    if (!spec)
      throw common::ConfigError("command line --body " + b, "", "expected NAME or NAME@SENSOR");
    bodies.push_back(*spec);
  }

  common::SteadyClock clock;
  const int64_t t0 = clock.now().count();
  std::vector<std::deque<int64_t>> recent(bodies.size());  // receive times of the last second
  boost::asio::io_context io;
  auto params = protocol::vrpn::client_params(mocap, bodies);
  protocol::vrpn::MocapClient client(io, params, clock, [&](const protocol::vrpn::BodyPose& p) {
    auto& r = recent[p.body];
    r.push_back(p.receive_time_ns);
    while (r.front() < p.receive_time_ns - 1'000'000'000) r.pop_front();
    std::printf(
        "%-16s t=%10.4f  p=[% .4f % .4f % .4f] m  q=[% .4f % .4f % .4f % .4f]  %5.1f Hz%s\n",
        protocol::vrpn::to_string(bodies[p.body]).c_str(), (p.receive_time_ns - t0) / 1e9,
        p.p_world.x(), p.p_world.y(), p.p_world.z(), p.q_world_body.w(), p.q_world_body.x(),
        p.q_world_body.y(), p.q_world_body.z(), static_cast<double>(r.size()),
        p.velocity_valid ? "" : "  (no velocity yet)");
    std::fflush(stdout);
  });
  spdlog::info("mocap: reading {} body(ies) from {} ({}), frame {}", bodies.size(), mocap.server,
               mocap.mode == protocol::vrpn::TransportMode::kUdp ? "udp" : "tcp", mocap.frame);
  client.start();
  common::run_until_signal(io, {}, {}, [&] { client.stop(); });
  const auto s = client.stats();
  spdlog::info("mocap: {} messages, {} reports of our bodies, {} of other devices, {} malformed",
               s.messages, s.reports, s.other_devices, s.malformed);
  return 0;
}

}  // namespace alight::ground_station
