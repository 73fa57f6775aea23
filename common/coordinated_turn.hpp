#pragma once

#include <Eigen/Core>

namespace alight::common {

// The target's state [x y z psi vx vy vz omega] (m, rad, m/s, rad/s) moved on by dt at its
// own speed and turn rate, the turn exact for a constant omega (so that steps compose: dt at
// once or in parts agree); with F, its Jacobian at s. The ground station's filter predicts
// with it, and whatever moves a prediction further on (a lead for an autopilot) uses the same.
Eigen::Matrix<double, 8, 1> coordinated_turn(const Eigen::Matrix<double, 8, 1>& s, double dt,
                                             Eigen::Matrix<double, 8, 8>* F = nullptr);

}  // namespace alight::common
