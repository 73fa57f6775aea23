#pragma once

#include <cstdint>
#include <string>

#include "common/params.hpp"

namespace alight::protocol {

// Timing shared by both ends of a link.
struct LinkTiming {
  double heartbeat_period_s = 0.1;
  double peer_timeout_s = 0.5;             // no valid frame for this long: the peer is gone
  uint32_t max_reliable_bytes = 8u << 20;  // unsent never-dropped messages queued for a peer
};

struct ServerParams : LinkTiming {
  std::string bind_address = "0.0.0.0";
  uint16_t port = 5760;
};

struct ClientParams : LinkTiming {
  std::string host = "127.0.0.1";  // numeric address: the drone's static binary has no resolver
  uint16_t port = 5760;
  double reconnect_min_s = 0.1;    // first retry delay; doubles on each failure
  double reconnect_max_s = 2.0;    // cap of the retry delay
};

// Tables for the "link" section of ground_station's and drone_app's configuration.
const common::ParamTable<ServerParams>& server_param_table();
const common::ParamTable<ClientParams>& client_param_table();

}  // namespace alight::protocol
