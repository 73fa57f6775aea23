#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>

namespace alight::protocol::vrpn {

// One rigid body: the VRPN tracker (device) name, as the mocap software names it ("drone",
// "Rigid Body 1"), and the sensor number within it (0 for Motive's and Vicon's rigid bodies).
struct BodySpec {
  std::string tracker;
  int32_t sensor = 0;
  bool operator==(const BodySpec&) const = default;
};

// "NAME" or "NAME@SENSOR"; nullopt when the name is empty or the sensor is not a number >= 0.
std::optional<BodySpec> parse_body_spec(const std::string& text);
std::string to_string(const BodySpec& b);

// From the mocap system's frame to our world frame (x forward, y right, z down) and to metres:
// p_world = scale * R p_mocap, q_world_body = R q_mocap_body R^-1 (the rigid body's own axes
// were defined in the mocap system's convention, so they turn with the same R).
struct AxisTransform {
  Eigen::Quaterniond R = Eigen::Quaterniond::Identity();
  double scale = 1.0;

  Eigen::Vector3d position(const Eigen::Vector3d& p_mocap) const { return scale * (R * p_mocap); }
  Eigen::Vector3d vector(const Eigen::Vector3d& v_mocap) const { return scale * (R * v_mocap); }
  // No renormalisation: with a unit R and a unit q the product is unit to rounding, and
  // the identity transform passes the server's numbers through unchanged.
  Eigen::Quaterniond attitude(const Eigen::Quaterniond& q_mocap) const { return R * q_mocap * R.conjugate(); }
  // From our world back to the mocap system's frame and units: what a server (the simulator's)
  // must send for this transform to give the world pose.
  AxisTransform inverse() const { return {R.conjugate(), 1.0 / scale}; }
};

// Named conventions, each with x as the lab's forward axis:
//  "ned":  the mocap frame already is x forward, y right, z down.
//  "z_up": x forward, y left, z up (Vicon's default, Motive's "Z up" option).
//  "y_up": x forward, y up, z right (Motive's default streaming frame).
std::optional<AxisTransform> axis_preset(const std::string& name, double scale = 1.0);

// A pose of one of the client's bodies, in our world frame.
struct BodyPose {
  size_t body = 0;                    // index in the client's body list
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();      // m
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();      // m/s
  bool velocity_valid = false;
  bool velocity_from_server = false;  // the server sent it; else estimated from positions
  int64_t receive_time_ns = 0;        // our clock: what control uses
  double server_time_s = 0;           // the server's stamp: used only for intervals
};

}  // namespace alight::protocol::vrpn
