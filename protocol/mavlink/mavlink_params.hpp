#pragma once

#include <string>

#include "common/params.hpp"
#include "protocol/mavlink/landing_target_link.hpp"

namespace alight::protocol::mavlink {

// The "mavlink" section of ground_station's configuration, and of drone_app's on a companion
// computer: where the LANDING_TARGETs go, and in which autopilot's form.
struct MavlinkConfig {
  std::string output;  // "" (none), or an OutputAddress as text
  Flavour flavour = Flavour::kPx4;
  TargetSource target = TargetSource::kPredicted;
  int system_id = 1;
  int component_id = 191;
  int autopilot_component_id = 1;
  double world_yaw_deg = 0;
  double lead_s = 0;
  std::string signing_key_file;  // "" (no signing) or a file of the 32-byte secret, as --key's
  int link_id = 0;
};

const common::ParamTable<MavlinkConfig>& mavlink_param_table();

// The link's configuration, the signing key read from its file. Throws common::ConfigError
// where the file cannot be read or holds no key.
LinkConfig link_config(const MavlinkConfig& c);
// What the section sends where, for the log: "LANDING_TARGET of every answer to udp://... (PX4's
// form, predicted state, system 1), unsigned".
std::string describe(const MavlinkConfig& c);

}  // namespace alight::protocol::mavlink
