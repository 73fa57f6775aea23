#pragma once

#include <Eigen/Core>
#include <random>

// The air the drone flies in: a mean wind plus gusts, each axis an Ornstein-Uhlenbeck process
// (a gust of the given spread that fades over its time constant), and the ground effect of
// rotors near a surface. Pure and seeded.
namespace alight::sim {

struct WindParams {
  Eigen::Vector3d mean_mps = Eigen::Vector3d::Zero();  // world axes (z down)
  double gust_sigma_mps = 0;  // the gusts' spread on each horizontal axis; a third of it vertically
  double gust_tau_s = 2.0;    // how long a gust lasts
};

class Wind {
 public:
  Wind(const WindParams& p, uint32_t seed);
  // The wind now, dt after the previous call.
  Eigen::Vector3d step(double dt);

 private:
  WindParams p_;
  std::mt19937 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  Eigen::Vector3d gust_ = Eigen::Vector3d::Zero();
};

// Cheeseman and Bennett's ground effect: a rotor of radius R at height z over a surface gives
// 1 / (1 - (R / 4z)^2) times its thrust out of ground effect. Below z = R / 2, where the model
// leaves its range, it is held at that height's 4/3.
double ground_effect_gain(double height_m, double rotor_radius_m);

}  // namespace alight::sim
