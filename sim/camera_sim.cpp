#include "sim/camera_sim.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace alight::sim {

CameraSim::CameraSim(const common::CameraModel& camera, const common::MarkerLayout& layout, const CameraSimParams& p,
                     uint32_t seed)
    : camera_(camera), renderer_(camera, layout), p_(p), rng_(seed) {
  for (size_t i = 1; i < layout.markers.size(); ++i) {
    if (layout.markers[i].side_m > layout.markers[outer_].side_m) outer_ = i;
  }
}

int CameraSim::subframes_for(const Eigen::Isometry3d& first, const Eigen::Isometry3d& last) const {
  // The plate is behind the camera or far out of view: nothing sharp to smear.
  if ((first * Eigen::Vector3d::Zero()).z() <= 0.05 || (last * Eigen::Vector3d::Zero()).z() <= 0.05) return 1;
  const auto a = renderer_.project_corners(first, outer_), b = renderer_.project_corners(last, outer_);
  double motion = 0;
  for (size_t k = 0; k < 4; ++k) motion = std::max(motion, (a[k] - b[k]).norm());
  if (!std::isfinite(motion)) return 1;
  return std::clamp(static_cast<int>(std::ceil(motion / p_.blur_step_px)), 1, p_.max_blur_subframes);
}

cv::Mat CameraSim::capture(const std::vector<Eigen::Isometry3d>& poses, double t_s) {
  double gain = 1.0;
  for (const auto& e : p_.exposure_changes) {
    if (t_s >= e.start_s && t_s < e.start_s + e.duration_s) gain *= e.gain;
  }
  const int n = poses.size() < 2 ? 1 : subframes_for(poses.front(), poses.back());
  std::vector<Eigen::Isometry3d>& subframes = subframes_;
  subframes.clear();
  for (int i = 0; i < n; ++i) {
    // Evenly spaced instants over the exposure, each taken from the nearest pose given.
    const double u = n == 1 ? 0.5 : static_cast<double>(i) / (n - 1);
    subframes.push_back(poses[static_cast<size_t>(std::lround(u * static_cast<double>(poses.size() - 1)))]);
  }
  cv::Mat& acc = acc_;
  acc.create(camera_.height, camera_.width, CV_32FC1);
  acc.setTo(0);
  if (p_.reference_render) {
    RenderOptions sharp;
    sharp.supersample = p_.supersample;
    sharp.exposure = gain;
    for (const auto& T : subframes) cv::accumulate(renderer_.render(T, sharp, rng_), acc);
    acc /= n;
  } else {
    renderer_.expose(subframes, gain, acc, scratch_);
  }
  for (const auto& o : p_.occlusions) {
    if (t_s < o.start_s || t_s >= o.start_s + o.duration_s) continue;
    const int x0 = std::clamp(static_cast<int>(o.rect[0] * camera_.width), 0, camera_.width);
    const int y0 = std::clamp(static_cast<int>(o.rect[1] * camera_.height), 0, camera_.height);
    const int x1 = std::clamp(static_cast<int>(o.rect[2] * camera_.width), x0, camera_.width);
    const int y1 = std::clamp(static_cast<int>(o.rect[3] * camera_.height), y0, camera_.height);
    acc(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(cv::Scalar(45 * gain));
  }
  cv::Mat* image = &acc;
  if (p_.defocus_sigma_px > 0) {
    cv::GaussianBlur(acc, defocused_, cv::Size(0, 0), p_.defocus_sigma_px);
    image = &defocused_;
  }
  if (p_.noise_sigma > 0) add_fast_gaussian_noise(*image, p_.noise_sigma, rng_);
  cv::Mat out;
  image->convertTo(out, CV_8UC1);
  return out;
}

}  // namespace alight::sim
