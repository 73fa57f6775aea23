#include "ground_station/command_client.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdio>
#include <optional>

#include "common/config.hpp"
#include "ground_station/operator_console.hpp"
#include "protocol/auth.hpp"
#include "protocol/link/link_client.hpp"
#include "protocol/vrpn/mocap_params.hpp"

namespace alight::ground_station {

namespace asio = boost::asio;

int run_command(const common::CommonOptions& opts, const CommandOptions& o) {
  const auto kind = parse_command_word(o.kind);
  if (!kind) throw common::ConfigError("command", "", "'" + o.kind + "': expected start, land, abort or kill");

  protocol::ClientParams cp;
  auto cfg = common::Config::from_file(opts.config_file);
  cfg.add_overrides(opts.overrides);
  const auto server = cfg.get(protocol::server_param_table());
  cp.port = server.port;
  cp.host = server.bind_address == "0.0.0.0" ? "127.0.0.1" : server.bind_address;
  if (!o.server.empty() && !protocol::vrpn::parse_server(o.server, cp.host, cp.port)) {
    throw common::ConfigError("--server", "", "'" + o.server + "': expected a numeric HOST[:PORT]");
  }
  const auto key = protocol::auth::key_from_options(opts.key_file, opts.insecure, cp.host);

  protocol::Command cmd;
  cmd.command_id = static_cast<uint32_t>(std::chrono::steady_clock::now().time_since_epoch().count() & 0x7fffffff);
  cmd.kind = *kind;
  cmd.drone_id = o.drone;
  protocol::Hello hello;
  hello.role = protocol::Role::kConsole;
  hello.software = std::string("ground_station command ") + ALIGHT_VERSION;

  common::SteadyClock clock;
  asio::io_context io;
  asio::steady_timer resend(io), deadline(io);
  std::optional<protocol::CommandAck> answer;
  // Set by the answer or the deadline. A resend whose timer had already fired when the deadline
  // cancelled it still runs: it must not start the cycle again, or io.run() never returns.
  bool done = false;
  protocol::LinkClient* link_ptr = nullptr;
  std::function<void()> send_again = [&] {
    if (done) return;
    link_ptr->send(cmd);
    if (cmd.kind != protocol::CommandKind::kKill) return;
    // A kill is repeated until acknowledged: a lost or late first copy must not leave the
    // motors running.
    resend.expires_after(std::chrono::milliseconds(100));
    resend.async_wait([&](const boost::system::error_code& ec) {
      if (!ec) send_again();
    });
  };
  protocol::LinkClient::Handlers h;
  h.on_connected = [&](const protocol::Hello&) { send_again(); };
  h.on_message = [&](protocol::Message&& m) {
    const auto* ack = std::get_if<protocol::CommandAck>(&m);
    if (!ack || ack->command_id != cmd.command_id || answer) return;
    answer = *ack;
    done = true;
    resend.cancel();
    deadline.cancel();
    link_ptr->stop();
  };
  protocol::LinkClient link(io, cp, clock, hello, h);
  link_ptr = &link;
  if (key) link.set_key(*key);
  deadline.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(o.timeout_s)));
  deadline.async_wait([&](const boost::system::error_code& ec) {
    if (ec) return;
    done = true;
    resend.cancel();
    link.stop();
  });
  link.start();
  io.run();
  const std::string who = o.drone.empty() ? "the drone" : "drone '" + o.drone + "'";
  if (!answer) {
    std::printf("%s: no answer to %s within %.1f s (is ground_station serving on %s:%u%s?)\n", who.c_str(), o.kind.c_str(),
                o.timeout_s, cp.host.c_str(), cp.port, key ? " with the same key" : "");
    return 3;
  }
  std::printf("%s: %s %s: %s\n", who.c_str(), o.kind.c_str(), answer->accepted ? "accepted" : "refused",
              answer->reason.c_str());
  return answer->accepted ? 0 : 1;
}

}  // namespace alight::ground_station
