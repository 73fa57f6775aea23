#include "sim/wind.hpp"

#include <algorithm>
#include <cmath>

namespace alight::sim {

Wind::Wind(const WindParams& p, uint32_t seed) : p_(p), rng_(seed) {}

Eigen::Vector3d Wind::step(double dt) {
  if (p_.gust_sigma_mps <= 0) return p_.mean_mps;
  // The exact discrete step of an OU process: the gust keeps exp(-dt / tau) of itself and
  // draws the rest of its variance afresh, so its spread is sigma at any step size.
  const double keep = std::exp(-dt / p_.gust_tau_s);
  const double fresh = std::sqrt(1 - keep * keep);
  const Eigen::Vector3d sigma(p_.gust_sigma_mps, p_.gust_sigma_mps, p_.gust_sigma_mps / 3);
  for (int i = 0; i < 3; ++i) gust_[i] = keep * gust_[i] + fresh * sigma[i] * unit_(rng_);
  return p_.mean_mps + gust_;
}

double ground_effect_gain(double height_m, double rotor_radius_m) {
  if (rotor_radius_m <= 0) return 1;
  const double z = std::max(height_m, rotor_radius_m / 2);
  const double r = rotor_radius_m / (4 * z);
  return 1 / (1 - r * r);
}

}  // namespace alight::sim
