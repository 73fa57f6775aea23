#include "protocol/vrpn/mocap_params.hpp"

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <charconv>

namespace alight::protocol::vrpn {

bool parse_server(const std::string& text, std::string& host, uint16_t& port) {
  // An IPv6 address has colons of its own: "[::1]:3883" or a bare "::1".
  std::string h = text;
  std::string p;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos) return false;
    h = text.substr(1, close - 1);
    if (close + 1 < text.size()) {
      if (text[close + 1] != ':') return false;
      p = text.substr(close + 2);
    }
  } else if (std::count(text.begin(), text.end(), ':') == 1) {
    h = text.substr(0, text.find(':'));
    p = text.substr(text.find(':') + 1);
  }
  boost::system::error_code ec;
  boost::asio::ip::make_address(h, ec);
  if (ec) return false;
  host = h;
  port = kDefaultPort;
  if (!p.empty() || text.back() == ':') {
    int v = 0;
    const auto r = std::from_chars(p.data(), p.data() + p.size(), v);
    if (r.ec != std::errc{} || r.ptr != p.data() + p.size() || v < 1 || v > 65535) return false;
    port = static_cast<uint16_t>(v);
  }
  return true;
}

const common::ParamTable<MocapConfig>& mocap_param_table() {
  static const auto table = [] {
    common::ParamTable<MocapConfig> t("mocap");
    t.add("enabled", &MocapConfig::enabled, true, "", "read poses from a VRPN server")
        .add("server", &MocapConfig::server, std::string("127.0.0.1:3883"), "",
             "VRPN server: numeric address, optionally :port")
        .add_choice("mode", &MocapConfig::mode, TransportMode::kUdp,
                    {{"udp", TransportMode::kUdp}, {"tcp", TransportMode::kTcp}},
                    "udp: VRPN's default (tracker data in datagrams); tcp: everything on one TCP connection")
        .add("frame", &MocapConfig::frame, std::string("y_up"), "",
             "the mocap system's axes, x forward: ned, z_up (Vicon) or y_up (Motive's default)")
        .add("scale", &MocapConfig::scale, 1.0, "m/unit", "mocap units to metres (0.001 for millimetres)",
             {1e-6, 1e3})
        .add("drone_body", &MocapConfig::drone_body, std::string("drone"), "",
             "the drone's rigid body: tracker NAME or NAME@SENSOR")
        .add("target_body", &MocapConfig::target_body, std::string("ugv"), "",
             "the landing platform's rigid body: tracker NAME or NAME@SENSOR")
        .add("stale_after_s", &MocapConfig::stale_after_s, 0.2, "s", "a body with no report for this long is stale",
             {0.005, 10.0})
        .add("silence_timeout_s", &MocapConfig::silence_timeout_s, 2.0, "s",
             "no message at all from the server for this long: reconnect", {0.05, 60.0})
        .add("reconnect_min_s", &MocapConfig::reconnect_min_s, 0.1, "s", "first reconnect delay", {0.01, 10.0})
        .add("reconnect_max_s", &MocapConfig::reconnect_max_s, 2.0, "s", "cap of the doubling reconnect delay",
             {0.01, 60.0})
        .add("lob_retry_s", &MocapConfig::lob_retry_s, 0.5, "s",
             "udp mode: how often the request for the server to connect back is sent until it does", {0.01, 10.0})
        .add("velocity_tau_s", &MocapConfig::velocity_tau_s, 0.05, "s",
             "low-pass time constant of velocities estimated from positions", {0.0, 5.0});
    t.require("server",
              [](const MocapConfig& c) {
                std::string h;
                uint16_t p;
                return parse_server(c.server, h, p);
              },
              "a numeric address with an optional :port in [1, 65535], e.g. 192.168.1.5:3883")
        .require("frame", [](const MocapConfig& c) { return axis_preset(c.frame).has_value(); },
                 "one of: ned, z_up, y_up")
        .require("drone_body", [](const MocapConfig& c) { return parse_body_spec(c.drone_body).has_value(); },
                 "a tracker name, optionally @SENSOR with SENSOR >= 0")
        .require("target_body", [](const MocapConfig& c) { return parse_body_spec(c.target_body).has_value(); },
                 "a tracker name, optionally @SENSOR with SENSOR >= 0")
        .require("reconnect_max_s", [](const MocapConfig& c) { return c.reconnect_max_s >= c.reconnect_min_s; },
                 "reconnect_max_s >= reconnect_min_s");
    return t;
  }();
  return table;
}

MocapClientParams client_params(const MocapConfig& c, std::vector<BodySpec> bodies) {
  MocapClientParams p;
  parse_server(c.server, p.server_address, p.server_port);
  p.mode = c.mode;
  p.bodies = std::move(bodies);
  p.axes = *axis_preset(c.frame, c.scale);
  p.stale_after_s = c.stale_after_s;
  p.silence_timeout_s = c.silence_timeout_s;
  p.reconnect_min_s = c.reconnect_min_s;
  p.reconnect_max_s = c.reconnect_max_s;
  p.lob_retry_s = c.lob_retry_s;
  p.velocity_tau_s = c.velocity_tau_s;
  return p;
}

}  // namespace alight::protocol::vrpn
