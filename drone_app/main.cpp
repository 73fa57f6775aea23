// drone_app: the flight application. This build runs the link to the ground station; the
// control loop, mission and platforms (sim, ardrone2) come with their own issues.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdio>

#include "common/cli.hpp"
#include "common/config.hpp"
#include "common/logging.hpp"
#include "common/service_loop.hpp"
#include "drone_app/drone_params.hpp"
#include "protocol/link/link_client.hpp"

namespace {

using namespace alight;
namespace asio = boost::asio;

int run(const common::CommonOptions& opts) {
  auto cfg = common::Config::from_file(opts.config_file);
  cfg.add_overrides(opts.overrides);
  const auto drone = cfg.get(drone_app::drone_param_table());
  const auto link_params = cfg.get(protocol::client_param_table());
  cfg.check_all_used();

  common::SteadyClock clock;
  asio::io_context io;
  protocol::Hello hello;
  hello.role = protocol::Role::kDrone;
  hello.drone_id = drone.id;
  hello.camera_model_id = drone.camera_model;
  hello.software = std::string("drone_app ") + ALIGHT_VERSION;

  protocol::LinkClient* client_ptr = nullptr;
  protocol::LinkClient::Handlers h;
  h.on_message = [&](protocol::Message&& m) {
    if (const auto* cmd = std::get_if<protocol::Command>(&m)) {
      // No mission runs in this build, so no command can be carried out; say so to the operator.
      protocol::CommandAck ack;
      ack.command_id = cmd->command_id;
      ack.kind = cmd->kind;
      ack.accepted = false;
      ack.reason = "this drone_app build has no mission to command";
      client_ptr->send(ack);
    }
  };
  protocol::LinkClient client(io, link_params, clock, hello, h);
  client_ptr = &client;
  spdlog::info("drone '{}': connecting to the ground station at {}:{}", drone.id, link_params.host,
               link_params.port);
  client.start();

  common::run_until_signal(
      io, std::chrono::seconds(1),
      [&] {
        if (const auto conn = client.connection(); conn && client.connected()) {
          spdlog::info("status: link up, rtt {:.2f} ms, ground clock offset {:.3f} ms",
                       conn->stats().last_rtt_ns / 1e6, conn->stats().clock_offset_ns / 1e6);
        } else {
          spdlog::info("status: link down, retrying");
        }
      },
      [&] { client.stop(); });
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"alight drone_app: the flight application"};
  app.set_version_flag("--version", ALIGHT_VERSION);
  common::CommonOptions opts;
  common::add_common_options(app, opts, std::string(ALIGHT_CONFIG_DIR) + "/drone_app.yaml");
  std::string platform = "none";
  app.add_option("--platform", platform, "hardware to fly: none (link only)")
      ->check(CLI::IsMember({"none"}))
      ->capture_default_str();
  bool help_params = false;
  app.add_flag("--help-params", help_params,
               "list every configuration key with its default, unit and range");
  CLI11_PARSE(app, argc, argv);

  try {
    common::setup_logging("drone", opts.log_level, opts.log_file);
    if (help_params) {
      std::printf("%s%s", drone_app::drone_param_table().describe().c_str(),
                  protocol::client_param_table().describe().c_str());
      return 0;
    }
    return run(opts);
  } catch (const common::ConfigError& e) {
    spdlog::critical("configuration error: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
