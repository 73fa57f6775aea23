#include "drone_app/mission/calibration_pattern.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace alight::drone_app::mission {

PatternPoint pattern_at(const CalibrationPattern& p, double t_s) {
  constexpr double kTwoPi = 2 * std::numbers::pi;
  constexpr double kYawPeriodS = 8, kXPeriodS = 5, kYPeriodS = 7;
  PatternPoint out;
  const int leg = std::clamp(static_cast<int>(t_s / p.leg_s), 0, 2);
  out.height_m = p.low_m + 0.5 * leg * (p.high_m - p.low_m);
  out.yaw_offset_rad = p.yaw_rad * std::sin(kTwoPi * t_s / kYawPeriodS);
  const double wx = kTwoPi / kXPeriodS, wy = kTwoPi / kYPeriodS;
  out.offset = p.side_m * Eigen::Vector2d(std::sin(wx * t_s), std::sin(wy * t_s));
  out.velocity = p.side_m * Eigen::Vector2d(wx * std::cos(wx * t_s), wy * std::cos(wy * t_s));
  return out;
}

}  // namespace alight::drone_app::mission
