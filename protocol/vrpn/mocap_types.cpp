#include "protocol/vrpn/mocap_types.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

namespace alight::protocol::vrpn {

std::optional<BodySpec> parse_body_spec(const std::string& text) {
  BodySpec b;
  const auto at = text.rfind('@');
  b.tracker = text.substr(0, at);
  if (at != std::string::npos) {
    const char* first = text.data() + at + 1;
    const char* last = text.data() + text.size();
    const auto r = std::from_chars(first, last, b.sensor);
    if (first == last || r.ec != std::errc{} || r.ptr != last || b.sensor < 0) return std::nullopt;
  }
  if (b.tracker.empty()) return std::nullopt;
  return b;
}

std::string to_string(const BodySpec& b) { return b.tracker + "@" + std::to_string(b.sensor); }

std::optional<AxisTransform> axis_preset(const std::string& name, double scale) {
  AxisTransform t;
  t.scale = scale;
  if (name == "ned") {
    t.R = Eigen::Quaterniond::Identity();
  } else if (name == "z_up") {
    // y left -> right and z up -> down: a half turn about x.
    t.R = Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  } else if (name == "y_up") {
    // world y (right) = mocap z, world z (down) = -mocap y: a quarter turn about x.
    t.R = Eigen::Quaterniond(Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitX()));
  } else {
    return std::nullopt;
  }
  return t;
}

}  // namespace alight::protocol::vrpn
