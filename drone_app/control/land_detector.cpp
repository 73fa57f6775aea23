#include "drone_app/control/land_detector.hpp"

#include <cmath>

namespace alight::drone_app::control {

bool LandDetector::update(const Sample& s, double dt) {
  constexpr double kG = 9.81;
  const bool resting = s.thrust_fraction < p_.max_thrust_fraction && (!s.vz_known || std::abs(s.vz_mps) < p_.max_vz_mps) &&
                       std::abs(s.specific_force - kG) < p_.max_accel_error && s.rate_rad_s < p_.max_rate_rad_s;
  still_s_ = resting ? still_s_ + dt : 0;
  return landed();
}

}  // namespace alight::drone_app::control
