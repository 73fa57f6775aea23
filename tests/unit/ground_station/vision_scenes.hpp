#pragma once

#include <cmath>
#include <random>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "sim/marker_renderer.hpp"

// Random views of the target for the vision tests, as the paper's flights see it: near-nadir,
// any heading, small tilts and offsets.
namespace alight::ground_station::vision::testing {

struct View {
  double height_m = 1;
  Eigen::Isometry3d T_cam_target;
};

inline View random_view(std::mt19937& rng, double h, double max_offset_m, double max_tilt_rad) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  View v;
  v.height_m = h;
  v.T_cam_target = sim::camera_above_target(h, max_offset_m * u(rng), max_offset_m * u(rng), yaw(rng),
                                            max_tilt_rad * u(rng), max_tilt_rad * u(rng));
  return v;
}

// The realistic image condition of the measured notes: 1 px blur, noise 3.
inline sim::RenderOptions realistic() {
  sim::RenderOptions o;
  o.blur_sigma_px = 1.0;
  o.noise_sigma = 3.0;
  return o;
}

// The plate's up direction in the camera frame: what the drone's attitude gives the estimator.
inline Eigen::Vector3d up_in_camera(const Eigen::Isometry3d& T_cam_target) {
  return T_cam_target.linear() * Eigen::Vector3d::UnitZ();
}

}  // namespace alight::ground_station::vision::testing
