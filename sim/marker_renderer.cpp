#include "sim/marker_renderer.hpp"

#include <cmath>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace alight::sim {

namespace {

constexpr uint8_t kWhite = 235;
constexpr uint8_t kBlack = 20;

}  // namespace

MarkerRenderer::MarkerRenderer(const common::CameraModel& camera, const common::MarkerLayout& layout)
    : camera_(camera), layout_(layout) {
  if (layout.dictionary_id() < 0) throw std::invalid_argument("unknown ArUco dictionary " + layout.dictionary);
  const auto dict = cv::aruco::getPredefinedDictionary(layout.dictionary_id());
  // The finest level draws the smallest marker's cells with 32 texels each way.
  double smallest_cell = 1e9;
  for (size_t i = 0; i < layout.markers.size(); ++i) smallest_cell = std::min(smallest_cell, layout.cell_m(i));
  const double res = smallest_cell / 32;
  const double half = layout.plate_half_width_m();
  const int n = static_cast<int>(std::ceil(2 * half / res));
  Texture fine{cv::Mat(n, n, CV_8UC1, cv::Scalar(kWhite)), 2 * half / n, half};
  // Larger markers first, so nested ones are drawn over them.
  std::vector<size_t> order(layout.markers.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return layout.markers[a].side_m > layout.markers[b].side_m; });
  const int cells = layout.marker_bits + 2;
  for (size_t i : order) {
    const auto& m = layout.markers[i];
    const int side_px = static_cast<int>(std::lround(m.side_m / fine.metres_per_px / cells)) * cells;
    cv::Mat marker;
    cv::aruco::drawMarker(dict, m.id, side_px, marker, 1);
    cv::Mat shaded(marker.size(), CV_8UC1);
    shaded.setTo(kWhite);
    shaded.setTo(kBlack, marker < 128);
    // Place by an affine map: marker pixel -> target frame -> texture pixel (rotation allowed).
    const double c = std::cos(m.rotation_rad), s = std::sin(m.rotation_rad), k = m.side_m / side_px;
    auto to_tex = [&](double u, double v) {
      const double x = (u - side_px / 2.0) * k, y = (side_px / 2.0 - v) * k;
      const double tx = m.center_m.x() + c * x - s * y, ty = m.center_m.y() + s * x + c * y;
      return cv::Point2f(static_cast<float>((tx + half) / fine.metres_per_px), static_cast<float>((half - ty) / fine.metres_per_px));
    };
    const cv::Point2f src[3] = {{0, 0}, {static_cast<float>(side_px), 0}, {0, static_cast<float>(side_px)}};
    const cv::Point2f dst[3] = {to_tex(0, 0), to_tex(side_px, 0), to_tex(0, side_px)};
    cv::warpAffine(shaded, fine.image, cv::getAffineTransform(src, dst), fine.image.size(), cv::INTER_NEAREST,
                   cv::BORDER_TRANSPARENT);
  }
  build_levels(fine);
  build_floor();
}

MarkerRenderer::MarkerRenderer(const common::CameraModel& camera, const cv::Mat& texture, double width_m)
    : camera_(camera) {
  if (texture.type() != CV_8UC1 || texture.cols != texture.rows || texture.empty()) {
    throw std::invalid_argument("MarkerRenderer: the texture must be a square GRAY8 image");
  }
  build_levels({texture.clone(), width_m / texture.cols, width_m / 2});
  build_floor();
}

void MarkerRenderer::build_levels(Texture fine) {
  const double half = fine.half_width_m;
  plate_levels_.push_back(fine);
  while (plate_levels_.back().image.cols > 64) {
    Texture next = plate_levels_.back();
    cv::pyrDown(plate_levels_.back().image, next.image);
    next.metres_per_px = 2 * half / next.image.cols;
    plate_levels_.push_back(next);
  }
}

void MarkerRenderer::build_floor() {
  // A concrete-like floor, 12 m across at 1 cm per texel, with blotches of several sizes. Its
  // own generator (in the state OpenCV's global one starts in), so every renderer draws the
  // same floor however many came before it.
  cv::RNG rng(0xFFFFFFFFu);
  cv::Mat floor(1200, 1200, CV_32FC1, cv::Scalar(0));
  for (int scale : {3, 9, 27, 81}) {
    cv::Mat small(1200 / scale + 1, 1200 / scale + 1, CV_32FC1);
    rng.fill(small, cv::RNG::NORMAL, 0, 1);
    cv::Mat up;
    cv::resize(small, up, floor.size(), 0, 0, cv::INTER_CUBIC);
    floor += up * (4.0 + scale / 6.0);
  }
  floor += 105;
  floor.convertTo(floor_.image, CV_8UC1);
  floor_.metres_per_px = 0.01;
  floor_.half_width_m = 6.0;
}

void MarkerRenderer::warp(const Texture& t, const Eigen::Isometry3d& T, double scale, cv::Mat& dst, bool opaque) const {
  // texel (u, v) -> target (x, y, 0) -> ideal pixel: H = K_s [r1 r2 t] A. OpenCV puts pixel
  // centres at integers, so texel u spans [u - 0.5, u + 0.5] and its centre is at
  // x = (u + 0.5) res - half.
  const double r = t.metres_per_px;
  Eigen::Matrix3d A;
  A << r, 0, 0.5 * r - t.half_width_m, 0, -r, t.half_width_m - 0.5 * r, 0, 0, 1;
  Eigen::Matrix3d Rt;
  Rt.col(0) = T.linear().col(0);
  Rt.col(1) = T.linear().col(1);
  Rt.col(2) = T.translation();
  Eigen::Matrix3d Ks = camera_.K();
  Ks.row(0) *= scale;
  Ks.row(1) *= scale;
  Ks(0, 2) = (camera_.cx + 0.5) * scale - 0.5;
  Ks(1, 2) = (camera_.cy + 0.5) * scale - 0.5;
  const Eigen::Matrix3d H = Ks * Rt * A;
  cv::Matx33d h;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) h(r, c) = H(r, c);
  }
  cv::warpPerspective(t.image, dst, h, dst.size(), cv::INTER_LINEAR, opaque ? cv::BORDER_CONSTANT : cv::BORDER_TRANSPARENT,
                      cv::Scalar(60));
}

const MarkerRenderer::DistortionMap& MarkerRenderer::distortion_map(int s) const {
  std::lock_guard lock(maps_->mu);
  auto [it, fresh] = maps_->by_supersample.try_emplace(s);
  if (!fresh) return it->second;
  auto& m = it->second;
  m.x.create(camera_.height * s, camera_.width * s, CV_32FC1);
  m.y.create(m.x.size(), CV_32FC1);
  for (int v = 0; v < m.x.rows; ++v) {
    for (int u = 0; u < m.x.cols; ++u) {
      const Eigen::Vector2d n = camera_.undistort({(u + 0.5) / s - 0.5, (v + 0.5) / s - 0.5});
      m.x.at<float>(v, u) = static_cast<float>((camera_.fx * n.x() + camera_.cx + 0.5) * s - 0.5);
      m.y.at<float>(v, u) = static_cast<float>((camera_.fy * n.y() + camera_.cy + 0.5) * s - 0.5);
    }
  }
  return m;
}

cv::Mat MarkerRenderer::render(const Eigen::Isometry3d& T, const RenderOptions& o, std::mt19937& rng) const {
  const int s = std::max(1, o.supersample);
  cv::Mat ideal(camera_.height * s, camera_.width * s, CV_8UC1, cv::Scalar(60));
  // The floor is drawn in the plate's plane: it is only background, 0.2 m further changes
  // nothing the detector cares about.
  warp(floor_, T, s, ideal, true);
  // Pick the plate level whose texel is about one rendered pixel at the target's distance.
  const double distance = std::max(0.05, T.translation().norm());
  const double pixel_m = distance / (camera_.fx * s);
  size_t level = 0;
  while (level + 1 < plate_levels_.size() && plate_levels_[level + 1].metres_per_px <= pixel_m) ++level;
  warp(plate_levels_[level], T, s, ideal, false);

  cv::Mat img;
  if (camera_.has_distortion()) {
    const auto& map = distortion_map(s);
    cv::Mat distorted;
    cv::remap(ideal, distorted, map.x, map.y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(60));
    ideal = distorted;
  }
  if (s > 1) {
    cv::resize(ideal, img, cv::Size(camera_.width, camera_.height), 0, 0, cv::INTER_AREA);
  } else {
    img = ideal;
  }
  cv::Mat f;
  img.convertTo(f, CV_32FC1, o.exposure);
  if (o.blur_sigma_px > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), o.blur_sigma_px);
  if (o.noise_sigma > 0) add_gaussian_noise(f, o.noise_sigma, rng);
  f.convertTo(img, CV_8UC1);
  return img;
}

std::array<Eigen::Vector2d, 4> MarkerRenderer::project_corners(const Eigen::Isometry3d& T, size_t i) const {
  std::array<Eigen::Vector2d, 4> out;
  const auto c = layout_.corners(i);
  for (int k = 0; k < 4; ++k) out[k] = camera_.project(T * c[k]);
  return out;
}

bool MarkerRenderer::fully_in_view(const Eigen::Isometry3d& T, size_t i, double margin) const {
  for (const auto& c : layout_.corners(i)) {
    if ((T * c).z() <= 0) return false;
  }
  for (const auto& p : project_corners(T, i)) {
    if (p.x() < margin || p.y() < margin || p.x() > camera_.width - 1 - margin || p.y() > camera_.height - 1 - margin) {
      return false;
    }
  }
  return true;
}

void add_gaussian_noise(cv::Mat& image, double sigma, std::mt19937& rng) {
  cv::Mat noise(image.size(), CV_32FC1);
  cv::RNG cvrng(rng());
  cvrng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  image += noise;
}

Eigen::Isometry3d camera_above_target(double h, double ox, double oy, double yaw, double roll, double pitch) {
  // Camera frame in the target frame at zero yaw: optical axis (z) down onto the plate
  // (-target z), image x along target +x, image y (down the image) along target -y.
  Eigen::Matrix3d R_target_cam0;
  R_target_cam0.col(0) = Eigen::Vector3d(1, 0, 0);
  R_target_cam0.col(1) = Eigen::Vector3d(0, -1, 0);
  R_target_cam0.col(2) = Eigen::Vector3d(0, 0, -1);
  const Eigen::Matrix3d R_target_cam = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                       R_target_cam0 * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                       Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::Isometry3d T_target_cam = Eigen::Isometry3d::Identity();
  T_target_cam.linear() = R_target_cam;
  T_target_cam.translation() = Eigen::Vector3d(ox, oy, h);
  return T_target_cam.inverse();
}

}  // namespace alight::sim
