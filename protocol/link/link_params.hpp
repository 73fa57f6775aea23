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
  double hello_timeout_s = 2.0;            // the peer's Hello, and on a signed link its proof of the key
  uint32_t max_rejected_per_s = 50;        // more malformed or unverified frames in a second: closed
};

// The link's default TCP port. 5760, its first choice, is ArduPilot SITL's MAVLink port; this
// one is used by none of the tools a robotics lab runs beside alight: PX4 (4560, 14540-14580,
// 8888), ArduPilot (5760-5763, 14550), QGroundControl (14550, video 5600), ROS (11311),
// Gazebo (11345), rosbridge (9090), Foxglove's bridge (8765), Motive's NatNet (1510-1511),
// Vicon DataStream (801), VRPN (3883); and it is below 7400, where ROS 2's DDS ports start
// (RTPS: 7400 + 250 x domain + offsets that grow with the participants on a host).
inline constexpr uint16_t kDefaultLinkPort = 6934;

struct ServerParams : LinkTiming {
  std::string bind_address = "0.0.0.0";
  uint16_t port = kDefaultLinkPort;
  uint32_t max_sessions = 32;         // drones and consoles; more connections are refused
  uint32_t max_unproven_sessions = 8;  // not yet past Hello and the key's proof: the oldest goes first
};

struct ClientParams : LinkTiming {
  std::string host = "127.0.0.1";  // numeric address: the drone's static binary has no resolver
  uint16_t port = kDefaultLinkPort;
  double reconnect_min_s = 0.1;    // first retry delay; doubles on each failure
  double reconnect_max_s = 2.0;    // cap of the retry delay
};

// Tables for the "link" section of ground_station's and drone_app's configuration.
const common::ParamTable<ServerParams>& server_param_table();
const common::ParamTable<ClientParams>& client_param_table();

}  // namespace alight::protocol
