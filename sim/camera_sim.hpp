#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "sim/marker_renderer.hpp"

// The simulated down-looking camera: the marker renderer plus what a real sensor adds over an
// exposure: motion blur (the plate rendered at several poses across the exposure and averaged),
// defocus, sensor noise, exposure changes and occluders. Pure for a seed.
namespace alight::sim {

// A dark object over part of the image for a while (a hand, a cable, a shadow).
struct Occlusion {
  double start_s = 0, duration_s = 0;
  Eigen::Vector4d rect = Eigen::Vector4d(0, 0, 1, 1);  // x0 y0 x1 y1 as fractions of the image
};

// The image brightness scaled by gain for a while (auto-exposure lag, a light switched off).
struct ExposureChange {
  double start_s = 0, duration_s = 0;
  double gain = 1.0;
};

struct CameraSimParams {
  double rate_hz = 60;               // the AR.Drone 2 bottom camera
  double exposure_s = 0.008;         // shutter open time: what smears a moving plate
  // A rolling shutter's readout: the last row starts its exposure this long after the first.
  double readout_s = 0;
  int max_blur_subframes = 8;        // poses averaged over one exposure, at most
  double blur_step_px = 0.75;        // one subframe per this much image motion
  double defocus_sigma_px = 0.3;
  double noise_sigma = 2.0;  // grey levels: the read noise
  double shot_noise = 0;     // photon noise: a pixel's variance grows by this per grey level
  double vignetting = 0;     // the share of brightness lost at the image's corners (radial, r^2)
  // The share brighter at the image's edge towards the light than at its centre, and the
  // light's direction in the image, from +x (right) towards +y (down).
  double light_gradient = 0;
  double light_angle_rad = 0;
  int jpeg_quality = 85;  // of the frames the drone sends
  // The airframe's vibration shakes the camera: the image moves by this much RMS on each axis,
  // a sway at vibration_hz (and 1.13 times it on the other axis), which also smears it.
  double vibration_px = 0;
  double vibration_hz = 30;
  // Draws each subframe with MarkerRenderer::render at `supersample` times the resolution, as
  // the simulator did before expose(): for the benchmark and the tests that compare the two.
  // No scenario key sets them.
  bool reference_render = false;
  int supersample = 2;
  std::vector<Occlusion> occlusions;
  std::vector<ExposureChange> exposure_changes;
};

class CameraSim {
 public:
  CameraSim(const common::CameraModel& camera, const common::MarkerLayout& layout, const CameraSimParams& p,
            uint32_t seed);

  // One image whose exposure spans the poses given (T_cam_target at evenly spaced instants
  // from the shutter opening to its closing; one pose means no motion). With a rolling
  // shutter they span the first row's opening to the last row's closing (exposure_s plus
  // readout_s), and each band of rows is drawn over its own part of them. t_s is the middle
  // of the exposure, for the time-dependent effects.
  cv::Mat capture(const std::vector<Eigen::Isometry3d>& T_cam_target_over_exposure, double t_s);

  // How many subframes a motion from `first` to `last` over the exposure calls for.
  int subframes_for(const Eigen::Isometry3d& first, const Eigen::Isometry3d& last) const;
  const CameraSimParams& params() const { return p_; }
  const MarkerRenderer& renderer() const { return renderer_; }
  const common::CameraModel& camera() const { return camera_; }

 private:
  common::CameraModel camera_;
  MarkerRenderer renderer_;
  CameraSimParams p_;
  std::mt19937 rng_;
  size_t outer_ = 0;  // the largest marker, whose corners measure the image motion
  // Kept from frame to frame (see MarkerRenderer::Scratch).
  std::vector<Eigen::Isometry3d> subframes_;
  cv::Mat acc_, defocused_;
  cv::Mat lighting_;  // the vignetting and the light gradient, per pixel; empty without either
  MarkerRenderer::Scratch scratch_;
};

}  // namespace alight::sim
