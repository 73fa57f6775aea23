#pragma once

#include <Eigen/Core>

#include "common/quaternion.hpp"

// The flight that calibrates the rig (ground_station calibrate-rig): over a static marker, at
// three heights in turn, a slow yaw sweep and small sideways moves at once. The turns tell the
// camera's offset in the body from the marker's in the platform, the heights the camera's tilt
// from the marker's offset, the sideways moves the camera's turn about the body's z, and all
// the motion the images' stamp offset. Pure: where to be at a time since it began.
namespace alight::drone_app::mission {

struct CalibrationPattern {
  double low_m = 0.6, high_m = 1.4;  // heights over the marker, first and last (the middle between)
  double leg_s = 16;                 // time at each height
  double yaw_rad =
      45 * common::kRadPerDeg;       // the sweep's amplitude about the heading it began with
  double side_m = 0.15;              // the sideways moves' amplitude, on each axis
  double duration_s() const { return 3 * leg_s; }
};

struct PatternPoint {
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();    // from over the marker, world x y (m)
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // its rate (m/s)
  double height_m = 0;                                 // over the marker
  double yaw_offset_rad = 0;                           // from the heading it began with
};

// Periods of 8 s for the sweep and 5 s and 7 s for the moves on x and y: never in step, so the
// views cover the turns and the offsets together.
PatternPoint pattern_at(const CalibrationPattern& p, double t_s);

}  // namespace alight::drone_app::mission
