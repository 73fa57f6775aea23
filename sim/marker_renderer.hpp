#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "sim/plane_sampler.hpp"

namespace alight::sim {

struct RenderOptions {
  double blur_sigma_px = 0;    // Gaussian defocus blur
  double noise_sigma = 0;      // sensor noise, grey levels
  double exposure = 1.0;       // brightness factor (0.35 = dim)
  int supersample = 3;         // rendered at this many times the resolution, then area-averaged
};

// Draws the landing target (the marker layout on its white plate) lying on a textured floor,
// seen by a calibrated camera, as a GRAY8 image of the camera's size. Pure: the same inputs and
// random generator state give the same image. Used by the vision tests and by the simulator's
// camera.
class MarkerRenderer {
 public:
  MarkerRenderer(const common::CameraModel& camera, const common::MarkerLayout& layout);
  // Any square planar texture (GRAY8) spanning width_m, centred on the target frame's origin
  // with its rows along -y: a calibration board, for instance.
  MarkerRenderer(const common::CameraModel& camera, const cv::Mat& texture, double width_m);

  // T_cam_target maps points of the target frame into the camera frame. Draws the image
  // `supersample` times larger with OpenCV's warps, then averages it down: the reference
  // image, for the vision tests, and to hold expose() to.
  cv::Mat render(const Eigen::Isometry3d& T_cam_target, const RenderOptions& options, std::mt19937& rng) const;

  // Adds to `acc` (CV_32FC1, the camera's size) gain times the mean of the images seen from
  // each pose: one exposure, its poses spread over the shutter's opening. The simulator's
  // camera, at a fraction of render()'s cost: one bilinear sample per pixel and pose from the
  // plate level render() picks at twice the resolution, only where the plate's projection
  // falls; the floor, which is only background, once for the exposure (the mean of its poses'
  // floors), at half resolution and scaled up where the view is close enough for that to look
  // the same.
  // `scratch` is the caller's, kept from one call to the next: images allocated and freed
  // at every frame cost more in page faults than drawing them.
  // The rows [row0, row1) of an image seen from their own poses (a rolling shutter's band).
  struct Band {
    int row0 = 0, row1 = 0;
    std::vector<Eigen::Isometry3d> poses;
  };
  struct Scratch {
    cv::Mat coarse, under;
    std::vector<Eigen::Matrix3f> plane_from_ray;    // each band's poses', one band after the other
    std::vector<size_t> first_pose;                 // where each band's start in that list
    std::vector<cv::Rect> plate_boxes;              // and, per pose, the pixels the plate can cover
    std::vector<const PlaneTexture*> plate_levels;  // and the plate's level to draw
    std::vector<Band> bands;
  };
  void expose(const std::vector<Eigen::Isometry3d>& T_cam_target_over_exposure, double gain, cv::Mat& acc,
              Scratch& scratch) const;
  // The same, each band of rows exposed over its own poses, as a rolling shutter reads them
  // out one after the other, floor and plate alike. The bands run down the image from row 0
  // to its last, one after the other, each with at least one pose.
  void expose_bands(const std::vector<Band>& bands, double gain, cv::Mat& acc,
                    Scratch& scratch) const;

  // Where marker i's corners fall in the image (distorted pixels), and whether all four lie
  // inside the image with a margin of `margin_px`.
  std::array<Eigen::Vector2d, 4> project_corners(const Eigen::Isometry3d& T_cam_target, size_t i) const;
  bool fully_in_view(const Eigen::Isometry3d& T_cam_target, size_t i, double margin_px = 1.0) const;

 private:
  struct Texture {
    cv::Mat image;          // GRAY8
    double metres_per_px;   // texel size
    double half_width_m;    // the texture spans [-half, half] in x and y of the target frame
    PlaneTexture plane;     // the same, for expose()
  };
  static Texture texture(cv::Mat image, double half_width_m);
  // The level of a pyramid whose texel is about one pixel of the image supersampled s times,
  // at the target's distance.
  size_t level_for(const std::vector<Texture>& levels, const Eigen::Isometry3d& T_cam_target, double s) const;
  // Whether the plate covers every pixel wholly, seen from the pose whose plane-from-ray map
  // (expose()'s) is B.
  bool plate_covers_view(const Eigen::Matrix3f& B) const;
  // The rays (x/z, y/z, 1) of the grid's outermost pixels, its corners first.
  static std::vector<Eigen::Vector3f> border_rays(const RayGrid& grid);
  // The pixels the plate can cover (its projection's bounding box, with a margin).
  cv::Rect plate_box(const Eigen::Isometry3d& T_cam_target) const;
  void warp(const Texture& t, const Eigen::Isometry3d& T_cam_target, double scale, cv::Mat& dst, bool opaque) const;
  // For each distorted pixel of the image supersampled s times, where its ray lands in the
  // ideal one. Built on first use for each s and kept: building it undistorts every pixel
  // (0.7 million at 3x of 320x240), which took longer than all the rest of a frame.
  struct DistortionMap {
    cv::Mat x, y;  // CV_32FC1
  };
  const DistortionMap& distortion_map(int s) const;
  static std::vector<Texture> pyramid(Texture fine, int coarsest_cols);
  static Texture floor_texture();

  common::CameraModel camera_;
  common::MarkerLayout layout_;
  std::vector<Texture> plate_levels_;  // a pyramid, finest first: picked to match the view's scale
  Texture floor_;
  RayGrid pixels_;       // the camera's pixels' rays
  RayGrid half_pixels_;  // those of the image at half resolution, for the floor
  std::vector<Eigen::Vector3f> border_rays_;  // of pixels_
  struct MapCache {
    std::mutex mu;  // renders may run on several threads
    std::map<int, DistortionMap> by_supersample;
  };
  std::unique_ptr<MapCache> maps_ = std::make_unique<MapCache>();
};

// Adds zero-mean Gaussian noise of `sigma` to a CV_32FC1 image, from the generator's next draw,
// through cv::RNG: render()'s noise, kept as it was so that the vision tests, tuned on its
// frames, draw the same frames.
void add_gaussian_noise(cv::Mat& image, double sigma, std::mt19937& rng);
// The same distribution, to within 2^-16 of probability, eight times faster: the simulator's
// camera (CameraSim), where cv::RNG's Gaussian took longer than drawing the frame. With
// shot_noise, a pixel's variance is sigma^2 + shot_noise times its value (photon noise grows
// with the light).
void add_fast_gaussian_noise(cv::Mat& image, double sigma, std::mt19937& rng,
                             double shot_noise = 0);

// Camera pose above the target for tests: the camera `height_m` above the plate, offset in the
// target's x and y, turned by `yaw_rad` about the vertical, tilted by roll and pitch (rad),
// looking down. The camera's image top points along the target's +y at zero yaw.
Eigen::Isometry3d camera_above_target(double height_m, double offset_x_m = 0, double offset_y_m = 0,
                                      double yaw_rad = 0, double roll_rad = 0, double pitch_rad = 0);

}  // namespace alight::sim
