#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>

#include "protocol/mavlink/messages.hpp"
#include "protocol/messages.hpp"

// The ground station's answer as the LANDING_TARGET an autopilot's precision landing takes, in the
// form each autopilot's own source reads it:
//  - PX4 (src/modules/mavlink/mavlink_receiver.cpp) takes only position_valid = 1 in
//    MAV_FRAME_LOCAL_NED, as the target's absolute position in its local frame (x_abs, y_abs,
//    z_abs of landing_target_pose), and stamps it with time_usec through its TIMESYNC offset
//    (with the arrival time until that has converged). Its precision landing then flies to that
//    position and lands on it.
//  - ArduPilot (libraries/AC_PrecLand/AC_PrecLand_MAVLink.cpp) takes MAV_FRAME_BODY_FRD: with
//    position_valid = 1, x, y, z over distance as the unit vector from the camera to the
//    target in the body frame; otherwise the same vector from angle_x and angle_y; distance,
//    where positive, as the range (instead of its rangefinder's). It rotates the vector with its
//    own attitude of the measurement's instant (its PLND_LAG before arrival), so the vector must
//    be the body frame's at capture. Both forms are filled, so that versions that read either
//    take the same vector.
namespace alight::protocol::mavlink {

enum class Flavour { kPx4, kArduPilot };
// Which of the answer's target states is sent: the filter's N-step prediction (the target
// where it will be a horizon ahead of the image, which makes the autopilot lead a moving
// platform), the filtered state at the image, or the image's own measurement.
enum class TargetSource { kPredicted, kFiltered, kMeasured };

struct LandingTargetConfig {
  Flavour flavour = Flavour::kPx4;
  TargetSource target = TargetSource::kPredicted;
  // PX4: the autopilot's local frame against alight's world (both x forward or north, y
  // right or east, z down, the same origin): the heading of the world's x axis in it, degrees
  // clockwise seen from above. 0 where the mocap feeds the autopilot's estimator in the
  // world's own axes.
  double world_yaw_deg = 0;
  // predicted: the prediction moved on this much further, on the filter's own motion model (a
  // straight line, or the turn at the filter's turn rate). An autopilot that flies to a
  // position lags a moving one by its speed over the position loop's gain (PX4's MPC_XY_P,
  // 0.95 /s by default: about a second); a lead of that much cancels the lag.
  double lead_s = 0;
};

// The target's [x y z psi] in alight's world that the answer gives, by `source`; none where
// the answer has none to give: no marker in this image (a sensor that sees nothing sends
// nothing, so that the autopilot's own timeouts and search run), or no filter yet.
std::optional<Eigen::Vector4d> target_pose(const protocol::TargetState& answer, TargetSource source,
                                           double lead_s = 0);

// The drone's pose in the world at the image's capture (the image's own mocap pose).
struct DronePose {
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
};

// The message for an answer, stamped time_usec; none where target_pose has none, or
// (ArduPilot) without the drone's pose, or with the target not below the camera's plane.
// t_body_cam: the camera's centre in the body frame (the vector starts there, as ArduPilot's
// PLND_CAM_POS expects).
std::optional<LandingTarget> landing_target(const protocol::TargetState& answer,
                                            const std::optional<DronePose>& drone,
                                            const Eigen::Vector3d& t_body_cam, uint64_t time_usec,
                                            const LandingTargetConfig& config);

}  // namespace alight::protocol::mavlink
