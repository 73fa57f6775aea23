#include "protocol/mavlink/mavlink_params.hpp"

#include "protocol/auth.hpp"
#include "protocol/mavlink/output_address.hpp"

namespace alight::protocol::mavlink {

const common::ParamTable<MavlinkConfig>& mavlink_param_table() {
  static const auto table = [] {
    common::ParamTable<MavlinkConfig> t("mavlink");
    t.add("output", &MavlinkConfig::output, std::string(""), "",
          "where each answer goes as a LANDING_TARGET: udp://HOST:PORT (numeric host), "
          "serial:///dev/DEVICE:BAUD, or empty for nowhere")
        .add_choice("flavour", &MavlinkConfig::flavour, Flavour::kPx4,
                    {{"px4", Flavour::kPx4}, {"ardupilot", Flavour::kArduPilot}},
                    "px4: the target's position in the local NED frame; ardupilot: the vector to "
                    "it from the camera in the body frame at capture")
        .add_choice("target", &MavlinkConfig::target, TargetSource::kPredicted,
                    {{"predicted", TargetSource::kPredicted},
                     {"filtered", TargetSource::kFiltered},
                     {"measured", TargetSource::kMeasured}},
                    "the state sent: the filter's N-step prediction, its state at the image, or "
                    "the image's own measurement")
        .add("system_id", &MavlinkConfig::system_id, 1, "",
             "the drone's MAVLink system id (its autopilot's)", {1, 255})
        .add("component_id", &MavlinkConfig::component_id, 191, "",
             "the sender's component id (191: MAV_COMP_ID_ONBOARD_COMPUTER)", {1, 255})
        .add("autopilot_component_id", &MavlinkConfig::autopilot_component_id, 1, "",
             "the autopilot's component id, where TIMESYNC requests go", {1, 255})
        .add("world_yaw_deg", &MavlinkConfig::world_yaw_deg, 0.0, "deg",
             "px4: the heading of the world's x axis in the autopilot's local frame, clockwise "
             "from above",
             {-180.0, 180.0})
        .add("lead_s", &MavlinkConfig::lead_s, 0.0, "s",
             "predicted: this much further ahead, on the filter's motion model (an autopilot's "
             "tracking lag; see docs/px4-ardupilot.md)",
             {0.0, 5.0})
        .add("signing_key_file", &MavlinkConfig::signing_key_file, std::string(""), "",
             "MAVLink 2 signing: a file of the 32-byte secret (ground_station keygen makes one), "
             "or empty for unsigned")
        .add("link_id", &MavlinkConfig::link_id, 0, "", "the link id signed frames carry",
             {0, 255});
    t.require(
        "output",
        [](const MavlinkConfig& c) {
          return c.output.empty() || parse_output(c.output).has_value();
        },
        "empty, udp://HOST:PORT with a numeric host (udp://127.0.0.1:14540), or "
        "serial:///dev/DEVICE:BAUD with a baud of 9600, 19200, 38400, 57600, 115200, 230400, "
        "460800 or 921600 (serial:///dev/ttyUSB0:57600)");
    return t;
  }();
  return table;
}

LinkConfig link_config(const MavlinkConfig& c) {
  LinkConfig l;
  l.system_id = static_cast<uint8_t>(c.system_id);
  l.component_id = static_cast<uint8_t>(c.component_id);
  l.autopilot_component_id = static_cast<uint8_t>(c.autopilot_component_id);
  l.target = LandingTargetConfig{c.flavour, c.target, c.world_yaw_deg, c.lead_s};
  if (!c.signing_key_file.empty()) {
    protocol::auth::Key secret;
    if (const auto why = protocol::auth::load_key_file(c.signing_key_file, secret); !why.empty()) {
      throw common::ConfigError("the mavlink section", "mavlink.signing_key_file", why);
    }
    l.key = SigningKey{secret, static_cast<uint8_t>(c.link_id)};
  }
  return l;
}

std::string describe(const MavlinkConfig& c) {
  const char* target = c.target == TargetSource::kPredicted  ? "predicted"
                       : c.target == TargetSource::kFiltered ? "filtered"
                                                             : "measured";
  return "LANDING_TARGET of every answer to " + c.output + " (" +
         (c.flavour == Flavour::kPx4 ? "PX4's" : "ArduPilot's") + " form, " + target +
         " state, system " + std::to_string(c.system_id) + ")" +
         (c.signing_key_file.empty() ? ", unsigned" : ", signed");
}

}  // namespace alight::protocol::mavlink
