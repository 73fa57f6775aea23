#include "protocol/mavlink/landing_target.hpp"

#include <cmath>

#include "common/coordinated_turn.hpp"

namespace alight::protocol::mavlink {

namespace {

// MAV_FRAME's values (common.xml).
constexpr uint8_t kFrameLocalNed = 1;
constexpr uint8_t kFrameBodyFrd = 12;
// LANDING_TARGET_TYPE_VISION_FIDUCIAL: a marker seen by a camera.
constexpr uint8_t kTypeVisionFiducial = 2;

}  // namespace

std::optional<Eigen::Vector4d> target_pose(const protocol::TargetState& a, TargetSource source,
                                           double lead_s) {
  if (!a.detected) return std::nullopt;
  if (source == TargetSource::kMeasured) return a.measured;
  if (!a.filter_valid) return std::nullopt;
  if (source == TargetSource::kFiltered) return a.filtered.head<4>();
  if (lead_s <= 0) return a.predicted.head<4>();
  return Eigen::Vector4d(common::coordinated_turn(a.predicted, lead_s).head<4>());
}

std::optional<LandingTarget> landing_target(const protocol::TargetState& a,
                                            const std::optional<DronePose>& drone,
                                            const Eigen::Vector3d& t_body_cam, uint64_t time_usec,
                                            const LandingTargetConfig& config) {
  const auto pose = target_pose(a, config.target, config.lead_s);
  if (!pose) return std::nullopt;
  const Eigen::Vector3d target = pose->head<3>();
  LandingTarget m;
  m.time_usec = time_usec;
  m.type = kTypeVisionFiducial;
  m.position_valid = 1;
  if (config.flavour == Flavour::kPx4) {
    const Eigen::AngleAxisd to_local(config.world_yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d local = to_local * target;
    m.frame = kFrameLocalNed;
    m.x = static_cast<float>(local.x());
    m.y = static_cast<float>(local.y());
    m.z = static_cast<float>(local.z());
    // The platform's heading about the local frame's down axis.
    const Eigen::Quaterniond q(Eigen::AngleAxisd((*pose)(3), Eigen::Vector3d::UnitZ()) * to_local);
    m.q = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
           static_cast<float>(q.z())};
    return m;
  }
  if (!drone) return std::nullopt;
  const Eigen::Vector3d camera = drone->p_world_body + drone->q_world_body * t_body_cam;
  const Eigen::Vector3d r = drone->q_world_body.conjugate() * (target - camera);
  // Below the camera's plane (body z down), or the angles and the unit vector say nothing.
  if (r.z() <= 1e-3) return std::nullopt;
  m.frame = kFrameBodyFrd;
  m.x = static_cast<float>(r.x());
  m.y = static_cast<float>(r.y());
  m.z = static_cast<float>(r.z());
  m.distance = static_cast<float>(r.norm());
  // ArduPilot's unit vector from the angles is (-tan angle_y, tan angle_x, 1), normalised.
  m.angle_x = static_cast<float>(std::atan2(r.y(), r.z()));
  m.angle_y = static_cast<float>(std::atan2(-r.x(), r.z()));
  return m;
}

}  // namespace alight::protocol::mavlink
