#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>

#include "common/camera_model.hpp"

// The simulator camera's inner loop: where the rays of a pixel grid meet the target plane and
// what a texture lying on that plane shows there, one bilinear sample per ray. Written as
// loops the compiler vectorises (this file is built with -O3), because a lockstep flight draws
// 60 images per simulated second and a whole campaign waits on them.
namespace alight::sim {

// A GRAY8 texture spanning [-half, half] in x and y of the target plane, its rows along -y,
// kept inside a one-texel border of its own edge so that no lookup needs clamping.
struct PlaneTexture {
  PlaneTexture(const cv::Mat& image, double half_width_m);
  cv::Mat padded;
  // For each texel of `padded` but the last row and column, its own value and those of its
  // right, lower and lower-right neighbours, in the bytes of one word from the lowest: a
  // bilinear sample is one load instead of four scattered ones (the renderer's inner loop
  // waits on its loads).
  cv::Mat quads;  // CV_32SC1
  float half_width_m;
  double metres_per_texel;
};

// The normalised, undistorted rays (x/z, y/z) of a camera's pixels, or of every `stride`-th
// pixel each way: the pixels of the image at 1/stride of its resolution, whose centres sit
// where cv::resize puts them.
class RayGrid {
 public:
  RayGrid(const common::CameraModel& camera, int stride);
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  float focal_px() const { return focal_px_; }
  // The rays of the grid's pixels [u0, u1) in row v, into xn[0..] and yn[0..].
  void row(int v, int u0, int u1, float* xn, float* yn) const;

 private:
  int rows_, cols_;
  float focal_px_;  // the grid's, in its own pixels
  float x0_, dx_, y0_, dy_;  // a pinhole camera's rays are linear in the pixel
  cv::Mat table_;            // a distorted one's, CV_32FC2; empty for a pinhole camera
};

// For n rays (xn, yn) of a camera at the pose whose [r1 r2 t] (rotation columns and
// translation of T_cam_target) has inverse B, and whose grid has focal length focal_px:
// value[i] is the texture's bilinear sample where ray i meets the plane, and coverage[i] how
// much of that pixel the texture covers (0 off it or behind the lens, 1 inside, a ramp one
// pixel wide across its edge).
void sample_plane(const Eigen::Matrix3f& B, const float* xn, const float* yn, int n, const PlaneTexture& tex,
                  float focal_px, float* value, float* coverage);

}  // namespace alight::sim
