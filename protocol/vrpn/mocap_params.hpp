#pragma once

#include <string>

#include "common/params.hpp"
#include "protocol/vrpn/mocap_client.hpp"

namespace alight::protocol::vrpn {

// The "mocap" section of drone_app's and ground_station's configuration, as read from YAML.
struct MocapConfig {
  bool enabled = true;
  std::string server = "127.0.0.1:3883";  // numeric address, optional :port
  TransportMode mode = TransportMode::kUdp;
  std::string frame = "y_up";             // ned, z_up or y_up (see axis_preset)
  double scale = 1.0;                     // mocap units to metres
  std::string drone_body = "drone";       // NAME or NAME@SENSOR
  std::string target_body = "ugv";
  double stale_after_s = 0.2;
  double silence_timeout_s = 2.0;
  double reconnect_min_s = 0.1;
  double reconnect_max_s = 2.0;
  double lob_retry_s = 0.5;
  double velocity_tau_s = 0.05;
};

const common::ParamTable<MocapConfig>& mocap_param_table();

// Splits "HOST" or "HOST:PORT"; false when the host is not numeric or the port is bad.
bool parse_server(const std::string& text, std::string& host, uint16_t& port);

// Client parameters for the given bodies from the configuration (already validated).
MocapClientParams client_params(const MocapConfig& c, std::vector<BodySpec> bodies);

}  // namespace alight::protocol::vrpn
