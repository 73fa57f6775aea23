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
  if (p_.vignetting == 0 && p_.light_gradient == 0) return;
  // Measured from the image centre, in units of the distance to a corner.
  lighting_.create(camera_.height, camera_.width, CV_32FC1);
  const double cx = (camera_.width - 1) / 2.0, cy = (camera_.height - 1) / 2.0,
               corner = std::hypot(cx, cy);
  const double c = std::cos(p_.light_angle_rad), s = std::sin(p_.light_angle_rad);
  for (int v = 0; v < camera_.height; ++v) {
    for (int u = 0; u < camera_.width; ++u) {
      const double x = (u - cx) / corner, y = (v - cy) / corner;
      lighting_.at<float>(v, u) = static_cast<float>((1 - p_.vignetting * (x * x + y * y)) *
                                                     (1 + p_.light_gradient * (c * x + s * y)));
    }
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
  // Evenly spaced instants over poses [first, last], each taken from the nearest pose given.
  auto pick = [&](size_t first, size_t last, std::vector<Eigen::Isometry3d>& out) {
    out.clear();
    int n = last == first ? 1 : subframes_for(poses[first], poses[last]);
    // A vibration can swing the image and bring it back within one exposure.
    if (p_.vibration_px > 0) {
      for (size_t i = first + 1; i < last; ++i)
        n = std::max(n, subframes_for(poses[first], poses[i]));
    }
    for (int i = 0; i < n; ++i) {
      const double u = n == 1 ? 0.5 : static_cast<double>(i) / (n - 1);
      out.push_back(
          poses[first + static_cast<size_t>(std::lround(u * static_cast<double>(last - first)))]);
    }
  };
  cv::Mat& acc = acc_;
  acc.create(camera_.height, camera_.width, CV_32FC1);
  acc.setTo(0);
  if (p_.readout_s > 0 && !p_.reference_render) {
    // One band per millisecond of readout (the world's poses come at 1 kHz), each exposed
    // over its own exposure_s of the poses, later down the image.
    const int k = std::clamp(static_cast<int>(std::ceil(p_.readout_s * 1000)), 1, camera_.height);
    const double span = p_.exposure_s + p_.readout_s, last = static_cast<double>(poses.size() - 1);
    auto& bands = scratch_.bands;
    bands.resize(static_cast<size_t>(k));
    for (int b = 0; b < k; ++b) {
      const double open = p_.readout_s * (b + 0.5) / k;
      const auto first = static_cast<size_t>(std::lround(last * open / span));
      const auto end = static_cast<size_t>(std::lround(last * (open + p_.exposure_s) / span));
      bands[b].row0 = camera_.height * b / k;
      bands[b].row1 = camera_.height * (b + 1) / k;
      pick(first, end, bands[b].poses);
    }
    renderer_.expose_bands(bands, gain, acc, scratch_);
  } else {
    pick(0, poses.size() - 1, subframes_);
    if (p_.reference_render) {
      RenderOptions sharp;
      sharp.supersample = p_.supersample;
      sharp.exposure = gain;
      for (const auto& T : subframes_) cv::accumulate(renderer_.render(T, sharp, rng_), acc);
      acc /= static_cast<double>(subframes_.size());
    } else {
      renderer_.expose(subframes_, gain, acc, scratch_);
    }
  }
  for (const auto& o : p_.occlusions) {
    if (t_s < o.start_s || t_s >= o.start_s + o.duration_s) continue;
    const int x0 = std::clamp(static_cast<int>(o.rect[0] * camera_.width), 0, camera_.width);
    const int y0 = std::clamp(static_cast<int>(o.rect[1] * camera_.height), 0, camera_.height);
    const int x1 = std::clamp(static_cast<int>(o.rect[2] * camera_.width), x0, camera_.width);
    const int y1 = std::clamp(static_cast<int>(o.rect[3] * camera_.height), y0, camera_.height);
    acc(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(cv::Scalar(45 * gain));
  }
  if (!lighting_.empty()) cv::multiply(acc, lighting_, acc);
  cv::Mat* image = &acc;
  if (p_.defocus_sigma_px > 0) {
    cv::GaussianBlur(acc, defocused_, cv::Size(0, 0), p_.defocus_sigma_px);
    image = &defocused_;
  }
  if (p_.noise_sigma > 0 || p_.shot_noise > 0)
    add_fast_gaussian_noise(*image, p_.noise_sigma, rng_, p_.shot_noise);
  cv::Mat out;
  image->convertTo(out, CV_8UC1);
  return out;
}

}  // namespace alight::sim
