#include "protocol/link/link_params.hpp"

#include <boost/asio/ip/address.hpp>

namespace alight::protocol {

namespace {

bool numeric_address(const std::string& a) {
  boost::system::error_code ec;
  boost::asio::ip::make_address(a, ec);
  return !ec;
}

template <class S>
void add_timing(common::ParamTable<S>& t) {
  t.add("heartbeat_period_s", &S::heartbeat_period_s, 0.1, "s",
        "period of heartbeats sent to the peer", {0.005, 5.0})
      .add("peer_timeout_s", &S::peer_timeout_s, 0.5, "s",
           "a peer silent this long is dropped (server) or reconnected to (client)", {0.02, 60.0})
      .add("max_reliable_bytes", &S::max_reliable_bytes, uint32_t{8u << 20}, "B",
           "queued never-dropped messages for a peer that does not read; above it the peer is dropped",
           {uint32_t{1u << 16}, uint32_t{1u << 30}})
      .add("hello_timeout_s", &S::hello_timeout_s, 2.0, "s",
           "a peer whose Hello (and, signed, its proof of the key) has not come by then is dropped", {0.05, 60.0})
      .add("max_rejected_per_s", &S::max_rejected_per_s, uint32_t{50}, "",
           "malformed or unverified frames in one second past which the peer is dropped", {uint32_t{1}, uint32_t{100000}});
}

}  // namespace

const common::ParamTable<ServerParams>& server_param_table() {
  static const auto table = [] {
    common::ParamTable<ServerParams> t("link");
    t.add("bind_address", &ServerParams::bind_address, std::string("0.0.0.0"), "",
          "numeric address to listen on (0.0.0.0: every interface)")
        .add("port", &ServerParams::port, kDefaultLinkPort, "",
             "TCP port to listen on (0: any free one, named in the log)",
             {uint16_t{0}, uint16_t{65535}})
        .add("max_sessions", &ServerParams::max_sessions, uint32_t{32}, "",
             "drones and consoles connected at once; further connections are refused",
             {uint32_t{1}, uint32_t{1000}})
        .add("max_unproven_sessions", &ServerParams::max_unproven_sessions, uint32_t{8}, "",
             "connections not yet past their Hello and the key's proof; past it the oldest is "
             "dropped",
             {uint32_t{1}, uint32_t{1000}});
    add_timing(t);
    t.require("bind_address", [](const ServerParams& p) { return numeric_address(p.bind_address); },
              "a numeric IPv4 or IPv6 address");
    return t;
  }();
  return table;
}

const common::ParamTable<ClientParams>& client_param_table() {
  static const auto table = [] {
    common::ParamTable<ClientParams> t("link");
    t.add("host", &ClientParams::host, std::string("127.0.0.1"), "",
          "numeric address of the ground station")
        .add("port", &ClientParams::port, kDefaultLinkPort, "", "ground station's TCP port",
             {uint16_t{1}, uint16_t{65535}})
        .add("reconnect_min_s", &ClientParams::reconnect_min_s, 0.1, "s", "first reconnect delay",
             {0.01, 10.0})
        .add("reconnect_max_s", &ClientParams::reconnect_max_s, 2.0, "s",
             "cap of the doubling reconnect delay", {0.01, 60.0});
    add_timing(t);
    t.require("host", [](const ClientParams& p) { return numeric_address(p.host); },
              "a numeric IPv4 or IPv6 address (the drone's static binary has no name resolver)")
        .require("reconnect_max_s", [](const ClientParams& p) { return p.reconnect_max_s >= p.reconnect_min_s; },
                 "reconnect_max_s >= reconnect_min_s");
    return t;
  }();
  return table;
}

}  // namespace alight::protocol
