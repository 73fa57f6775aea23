#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

// The ground vehicle carrying the landing plate: a unicycle driven by a list of segments, each
// holding a speed and a turn rate for a while (speed changes are rate-limited, so stops and
// starts are smooth). Pure: state advances only in step().
namespace alight::sim {

struct Segment {
  double duration_s = 0;
  double speed_mps = 0;      // forward speed to reach, along the vehicle's heading
  double yaw_rate_rps = 0;   // turn rate while driving this segment
};

struct VehicleParams {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  // x, y (world, m) and heading (rad)
  double plate_height_m = 0.2;    // plate top above the floor (world z = -plate_height_m)
  double plate_half_m = 0.30;     // half the side of the square plate
  double max_accel_mps2 = 0.5;    // how fast speed changes
  // The plate rocks on the vehicle's suspension: about its x axis at bob_frequency_hz and
  // about its y axis at 0.7 of that, each by up to bob_amplitude_rad. 0: level.
  double bob_amplitude_rad = 0;
  double bob_frequency_hz = 2;
  std::vector<Segment> segments;  // after the last one the vehicle stops
};

struct VehicleState {
  double t = 0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double psi = 0;
  double speed = 0;
  double yaw_rate = 0;
  double roll = 0, pitch = 0;  // the plate's rocking, about its own x and y axes

  // The plate's centre on its top surface, in world.
  Eigen::Vector3d plate_centre(double plate_height_m) const { return {xy.x(), xy.y(), -plate_height_m}; }
  Eigen::Vector3d velocity() const { return {speed * std::cos(psi), speed * std::sin(psi), 0}; }
  Eigen::Quaterniond attitude() const { return Eigen::Quaterniond(Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ())); }
};

class GroundVehicle {
 public:
  explicit GroundVehicle(const VehicleParams& p);

  void step(double dt);
  const VehicleState& state() const { return s_; }
  const VehicleParams& params() const { return p_; }
  // Whether the world point (x, y) is over the plate.
  bool over_plate(const Eigen::Vector2d& xy) const;
  // The target frame (the marker layout's frame: x along the heading, z up out of the plate)
  // in world.
  Eigen::Isometry3d T_world_target() const;
  // The plate's attitude in world (x along the heading, z down), its rocking included.
  Eigen::Quaterniond plate_attitude() const;

 private:
  const Segment* segment_at(double t) const;
  VehicleParams p_;
  VehicleState s_;
};

}  // namespace alight::sim
