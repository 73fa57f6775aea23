#include "drone_app/control/vertical_speed.hpp"

#include <cmath>

namespace alight::drone_app::control {

void VerticalSpeedEstimator::predict(double accel_z, double dt) {
  if (valid_) vz_ += accel_z * dt;
}

void VerticalSpeedEstimator::sonar(int64_t time_ns, double height_m) {
  if (echo_ns_ && time_ns == *echo_ns_) return;  // the same echo again: nothing new
  if (echo_ns_ && time_ns > *echo_ns_) {
    // In doubles: stamps are the sensor's, and their difference must not overflow.
    const double gap = (static_cast<double>(time_ns) - static_cast<double>(*echo_ns_)) * 1e-9;
    if (gap < p_.min_sonar_baseline_s) return;  // the older echo stays the reference
    const double vz_sonar = -(height_m - echo_m_) / gap;  // the height falls as z grows
    if (gap <= p_.max_sonar_gap_s && std::abs(vz_sonar) <= p_.max_sonar_rate_mps) {
      if (valid_) {
        vz_ += p_.sonar_gain * (vz_sonar - vz_);
      } else {
        reset(vz_sonar);
      }
    }
  }
  echo_ns_ = time_ns;
  echo_m_ = height_m;
}

}  // namespace alight::drone_app::control
