#include "sim/marker_renderer.hpp"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <opencv2/aruco.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace alight::sim {

namespace {

constexpr uint8_t kWhite = 235;
constexpr uint8_t kBlack = 20;
constexpr uint8_t kBackground = 60;  // beyond the floor's edge

constexpr uint64_t kSplitMixStep = 0x9E3779B97F4A7C15ull;

// One row's rays and samples, for the thread drawing it.
struct RowBuffers {
  explicit RowBuffers(int n) : xn(n), yn(n), value(n), coverage(n) {}
  std::vector<float> xn, yn, value, coverage;
};

// body(v0, v1) over rows [0, rows) in stripes on OpenCV's thread pool. A lockstep flight waits
// on each frame, and the ground station, on the other core, waits on the frame too. A row's
// pixels are the same whichever thread draws them: the image does not depend on the
// threads.
template <typename Body>
void in_row_stripes(int rows, const Body& body) {
  // More stripes than cores, so that a core the station holds for a while is not waited for.
  constexpr int kStripes = 8;
  cv::parallel_for_(
      cv::Range(0, rows), [&](const cv::Range& r) { body(r.start, r.end); }, kStripes);
}

}  // namespace

MarkerRenderer::MarkerRenderer(const common::CameraModel& camera, const common::MarkerLayout& layout)
    : camera_(camera),
      layout_(layout),
      floor_(floor_texture()),
      pixels_(camera, 1),
      half_pixels_(camera, 2),
      border_rays_(border_rays(pixels_)) {
  if (layout.dictionary_id() < 0) throw std::invalid_argument("unknown ArUco dictionary " + layout.dictionary);
  const auto dict = cv::aruco::getPredefinedDictionary(layout.dictionary_id());
  // The finest level draws the smallest marker's cells with 32 texels each way.
  double smallest_cell = 1e9;
  for (size_t i = 0; i < layout.markers.size(); ++i) smallest_cell = std::min(smallest_cell, layout.cell_m(i));
  const double res = smallest_cell / 32;
  const double half = layout.plate_half_width_m();
  const int n = static_cast<int>(std::ceil(2 * half / res));
  cv::Mat fine(n, n, CV_8UC1, cv::Scalar(kWhite));
  const double fine_m = 2 * half / n;
  // Larger markers first, so nested ones are drawn over them.
  std::vector<size_t> order(layout.markers.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return layout.markers[a].side_m > layout.markers[b].side_m; });
  const int cells = layout.marker_bits + 2;
  for (size_t i : order) {
    const auto& m = layout.markers[i];
    const int side_px = static_cast<int>(std::lround(m.side_m / fine_m / cells)) * cells;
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
      return cv::Point2f(static_cast<float>((tx + half) / fine_m), static_cast<float>((half - ty) / fine_m));
    };
    const cv::Point2f src[3] = {{0, 0}, {static_cast<float>(side_px), 0}, {0, static_cast<float>(side_px)}};
    const cv::Point2f dst[3] = {to_tex(0, 0), to_tex(side_px, 0), to_tex(0, side_px)};
    cv::warpAffine(shaded, fine, cv::getAffineTransform(src, dst), fine.size(), cv::INTER_NEAREST,
                   cv::BORDER_TRANSPARENT);
  }
  plate_levels_ = pyramid(texture(fine, half), 64);
}

MarkerRenderer::MarkerRenderer(const common::CameraModel& camera, const cv::Mat& image, double width_m)
    : camera_(camera),
      floor_(floor_texture()),
      pixels_(camera, 1),
      half_pixels_(camera, 2),
      border_rays_(border_rays(pixels_)) {
  if (image.type() != CV_8UC1 || image.cols != image.rows || image.cols < 2) {
    throw std::invalid_argument("MarkerRenderer: the texture must be a square GRAY8 image");
  }
  plate_levels_ = pyramid(texture(image.clone(), width_m / 2), 64);
}

MarkerRenderer::Texture MarkerRenderer::texture(cv::Mat image, double half) {
  const double metres_per_px = 2 * half / image.cols;
  PlaneTexture plane(image, half);
  return {std::move(image), metres_per_px, half, std::move(plane)};
}

std::vector<MarkerRenderer::Texture> MarkerRenderer::pyramid(Texture fine, int coarsest_cols) {
  std::vector<Texture> levels;
  levels.push_back(std::move(fine));
  while (levels.back().image.cols > coarsest_cols) {
    cv::Mat next;
    cv::pyrDown(levels.back().image, next);
    levels.push_back(texture(next, levels.back().half_width_m));
  }
  return levels;
}

MarkerRenderer::Texture MarkerRenderer::floor_texture() {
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
  cv::Mat image;
  floor.convertTo(image, CV_8UC1);
  return texture(image, 6.0);
}

size_t MarkerRenderer::level_for(const std::vector<Texture>& levels, const Eigen::Isometry3d& T, double s) const {
  const double distance = std::max(0.05, T.translation().norm());
  const double pixel_m = distance / (camera_.fx * s);
  size_t level = 0;
  while (level + 1 < levels.size() && levels[level + 1].metres_per_px <= pixel_m) ++level;
  return level;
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
                      cv::Scalar(kBackground));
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
  cv::Mat ideal(camera_.height * s, camera_.width * s, CV_8UC1, cv::Scalar(kBackground));
  // The floor is drawn in the plate's plane: it is only background, 0.2 m further changes
  // nothing the detector cares about.
  warp(floor_, T, s, ideal, true);
  warp(plate_levels_[level_for(plate_levels_, T, s)], T, s, ideal, false);

  cv::Mat img;
  if (camera_.has_distortion()) {
    const auto& map = distortion_map(s);
    cv::Mat distorted;
    cv::remap(ideal, distorted, map.x, map.y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(kBackground));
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

cv::Rect MarkerRenderer::plate_box(const Eigen::Isometry3d& T) const {
  const cv::Rect image(0, 0, camera_.width, camera_.height);
  // Points along the plate's edge, as a lens that bends straight lines leaves them.
  const double h = plate_levels_[0].half_width_m;
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  constexpr int kPerEdge = 8;
  for (int k = 0; k < 4 * kPerEdge; ++k) {
    const double f = 2.0 * (k % kPerEdge) / kPerEdge - 1;
    const int edge = k / kPerEdge;
    const Eigen::Vector3d p_target = edge == 0 ? Eigen::Vector3d(f * h, -h, 0)
                                     : edge == 1 ? Eigen::Vector3d(h, f * h, 0)
                                     : edge == 2 ? Eigen::Vector3d(-f * h, h, 0)
                                                 : Eigen::Vector3d(-h, -f * h, 0);
    const Eigen::Vector3d p = T * p_target;
    // Beside or behind the lens, or far outside the view, where a lens model folds back: the
    // plate may then cover any pixel.
    if (p.z() < 1e-3 || p.head<2>().norm() > 2 * p.z()) return image;
    const Eigen::Vector2d px = camera_.project(p);
    u0 = std::min(u0, px.x());
    v0 = std::min(v0, px.y());
    u1 = std::max(u1, px.x());
    v1 = std::max(v1, px.y());
  }
  constexpr double kMargin = 2;
  const cv::Rect box(cv::Point(static_cast<int>(std::floor(u0 - kMargin)), static_cast<int>(std::floor(v0 - kMargin))),
                     cv::Point(static_cast<int>(std::ceil(u1 + kMargin)), static_cast<int>(std::ceil(v1 + kMargin))));
  return box & image;
}

std::vector<Eigen::Vector3f> MarkerRenderer::border_rays(const RayGrid& grid) {
  const int w = grid.cols(), h = grid.rows();
  std::vector<float> x(static_cast<size_t>(w)), y(x.size());
  std::vector<Eigen::Vector3f> rays;
  auto take = [&](int v, int u0, int u1) {
    grid.row(v, u0, u1, x.data(), y.data());
    for (int i = 0; i < u1 - u0; ++i) rays.emplace_back(x[i], y[i], 1.f);
  };
  // The corners first: most views that the plate does not cover leave a corner out.
  for (const int v : {0, h - 1}) {
    take(v, 0, 1);
    take(v, w - 1, w);
  }
  for (const int v : {0, h - 1}) take(v, 1, w - 1);
  for (int v = 1; v < h - 1; ++v) {
    take(v, 0, 1);
    take(v, w - 1, w);
  }
  return rays;
}

bool MarkerRenderer::plate_covers_view(const Eigen::Matrix3f& B) const {
  // The image's outermost pixel centres, as rays. The plate is convex and a plane's points
  // are a projective map of the rays, so where these all fall inside it the whole view does;
  // and a point's depth is affine over the plane, so no pixel inside is further than the
  // furthest of them, nor its pixel larger on the plate.
  const double half = plate_levels_[0].half_width_m;
  const double pixel = 1.0 / pixels_.focal_px();
  double furthest = 0, nearest_edge_m = half;
  for (const auto& ray : border_rays_) {
    const Eigen::Vector3f p = B * ray;
    // p = (x, y, 1) / depth: behind the lens, or level with it, the plate is not all there is.
    if (!(p.z() > 0)) return false;
    const double depth = 1.0 / p.z(), edge_m = half - std::max(std::abs(p.x() / p.z()), std::abs(p.y() / p.z()));
    // Two pixels inside at the furthest depth: coverage is whole from half a pixel inside. A
    // point short of that at its own depth settles it.
    if (edge_m < 2 * depth * pixel) return false;
    furthest = std::max(furthest, depth);
    nearest_edge_m = std::min(nearest_edge_m, edge_m);
  }
  return nearest_edge_m >= 2 * furthest * pixel;
}

void MarkerRenderer::expose(const std::vector<Eigen::Isometry3d>& poses, double gain, cv::Mat& acc,
                            Scratch& scratch) const {
  scratch.bands.resize(1);
  scratch.bands[0].row0 = 0;
  scratch.bands[0].row1 = camera_.height;
  scratch.bands[0].poses = poses;
  expose_bands(scratch.bands, gain, acc, scratch);
}

void MarkerRenderer::expose_bands(const std::vector<Band>& bands, double gain, cv::Mat& acc,
                                  Scratch& scratch) const {
  CV_Assert(acc.type() == CV_32FC1 && acc.rows == camera_.height && acc.cols == camera_.width);
  CV_Assert(!bands.empty() && bands.front().row0 == 0 && bands.back().row1 == acc.rows);
  for (size_t b = 0; b < bands.size(); ++b) {
    CV_Assert(!bands[b].poses.empty() && (b == 0 || bands[b].row0 == bands[b - 1].row1));
  }
  // Every band's poses' plane-from-ray maps, one band after the other, and where each band's
  // start in that list.
  std::vector<Eigen::Matrix3f>& B = scratch.plane_from_ray;
  std::vector<size_t>& first_pose = scratch.first_pose;
  B.clear();
  first_pose.clear();
  for (const auto& band : bands) {
    first_pose.push_back(B.size());
    for (const auto& T : band.poses) {
      Eigen::Matrix3d M;
      M.col(0) = T.linear().col(0);
      M.col(1) = T.linear().col(1);
      M.col(2) = T.translation();
      B.push_back(M.inverse().cast<float>());
    }
  }
  // The band that image row v belongs to, at or after band b.
  auto band_of = [&](int v, size_t b) {
    while (v >= bands[b].row1) ++b;
    return b;
  };
  // The floor is only background: each band's rows get the mean floor over that band's poses,
  // drawn at half resolution and scaled up while a pixel of that spans at most 1.5 of its
  // texels, so that it looks as render() draws it. None where the plate covers every pixel at
  // every instant (the last half metre of a landing, the frames that cost most): it would be
  // drawn to be subtracted.
  const bool floor_seen =
      !std::all_of(B.begin(), B.end(), [&](const Eigen::Matrix3f& b) { return plate_covers_view(b); });
  if (!floor_seen) {
    scratch.under.create(acc.size(), CV_32FC1);
    scratch.under.setTo(0);
  } else {
    const double pixel_m =
        std::max(0.05, bands.front().poses.front().translation().norm()) / camera_.fx;
    const bool halve = 2 * pixel_m <= 1.5 * floor_.metres_per_px;
    const RayGrid& grid = halve ? half_pixels_ : pixels_;
    cv::Mat& floor = halve ? scratch.coarse : scratch.under;
    floor.create(grid.rows(), grid.cols(), CV_32FC1);
    in_row_stripes(floor.rows, [&](int v0, int v1) {
      RowBuffers row(floor.cols);
      size_t band = 0;
      for (int v = v0; v < v1; ++v) {
        // The band of the image row this floor row stands for.
        band = band_of(v * acc.rows / floor.rows, band);
        const size_t n = bands[band].poses.size();
        const float share = 1.f / static_cast<float>(n);
        grid.row(v, 0, floor.cols, row.xn.data(), row.yn.data());
        float* out = floor.ptr<float>(v);
        std::fill(out, out + floor.cols, 0.f);
        for (size_t i = first_pose[band]; i < first_pose[band] + n; ++i) {
          sample_plane(B[i], row.xn.data(), row.yn.data(), floor.cols, floor_.plane,
                       grid.focal_px(), row.value.data(), row.coverage.data());
          for (int u = 0; u < floor.cols; ++u) {
            out[u] += share * (kBackground + row.coverage[u] * (row.value[u] - kBackground));
          }
        }
      }
    });
    if (halve) cv::resize(scratch.coarse, scratch.under, acc.size(), 0, 0, cv::INTER_LINEAR);
    cv::scaleAdd(scratch.under, gain, acc, acc);
  }
  // The plate over it, where it falls at each instant of each band's exposure. Under the
  // plate's edge the exposure's mean floor stands for the floor of that instant: the same
  // image where the plate covers a pixel wholly or not at all; along the edge, one that grows
  // with how far the floor moves over the exposure (the fast-path test holds the whole image
  // to render()'s).
  std::vector<cv::Rect>& boxes = scratch.plate_boxes;
  std::vector<const PlaneTexture*>& levels = scratch.plate_levels;
  boxes.clear();
  levels.clear();
  for (const auto& band : bands) {
    for (const auto& pose : band.poses) {
      levels.push_back(&plate_levels_[level_for(plate_levels_, pose, 2)].plane);
      boxes.push_back(plate_box(pose) &
                      cv::Rect(0, band.row0, camera_.width, band.row1 - band.row0));
    }
  }
  in_row_stripes(acc.rows, [&](int v0, int v1) {
    RowBuffers row(acc.cols);
    for (size_t b = band_of(v0, 0); b < bands.size() && bands[b].row0 < v1; ++b) {
      const float weight = static_cast<float>(
          gain / static_cast<double>(std::max<size_t>(1, bands[b].poses.size())));
      for (size_t k = first_pose[b]; k < first_pose[b] + bands[b].poses.size(); ++k) {
        const cv::Rect& box = boxes[k];
        for (int v = std::max(v0, box.y); v < std::min(v1, box.y + box.height); ++v) {
          pixels_.row(v, box.x, box.x + box.width, row.xn.data(), row.yn.data());
          sample_plane(B[k], row.xn.data(), row.yn.data(), box.width, *levels[k],
                       pixels_.focal_px(), row.value.data(), row.coverage.data());
          float* out = acc.ptr<float>(v) + box.x;
          const float* below = scratch.under.ptr<float>(v) + box.x;
          for (int u = 0; u < box.width; ++u)
            out[u] += weight * row.coverage[u] * (row.value[u] - below[u]);
        }
      }
    }
  });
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

void add_fast_gaussian_noise(cv::Mat& image, double sigma, std::mt19937& rng, double shot_noise) {
  CV_Assert(image.type() == CV_32FC1);
  // The standard normal's quantiles at the centres of 2^16 bins of equal probability: a 16-bit
  // random index draws from the normal to within its bin (tails cut at 4.3 sigma), four per
  // 64-bit draw.
  static const std::vector<float> quantile = [] {
    std::vector<float> q(1 << 16);
    const boost::math::normal normal;
    for (size_t i = 0; i < q.size(); ++i) {
      q[i] = static_cast<float>(boost::math::quantile(normal, (static_cast<double>(i) + 0.5) / static_cast<double>(q.size())));
    }
    return q;
  }();
  // SplitMix64, seeded from the caller's generator: one draw of it per frame. Its state only
  // counts, so each row starts where the rows before it left it, whichever thread draws it.
  const uint64_t seed = (static_cast<uint64_t>(rng()) << 32) | rng();
  const uint64_t draws_per_row = static_cast<uint64_t>(image.cols + 3) / 4;
  const float s = static_cast<float>(sigma), read = static_cast<float>(sigma * sigma),
              shot = static_cast<float>(shot_noise);
  in_row_stripes(image.rows, [&](int v0, int v1) {
    uint64_t state = seed + kSplitMixStep * draws_per_row * static_cast<uint64_t>(v0);
    auto next = [&state] {
      uint64_t z = (state += kSplitMixStep);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      return z ^ (z >> 31);
    };
    for (int v = v0; v < v1; ++v) {
      float* p = image.ptr<float>(v);
      uint64_t bits = 0;
      for (int u = 0; u < image.cols; ++u) {
        if (u % 4 == 0) bits = next();
        const float spread = shot > 0 ? std::sqrt(read + shot * std::max(p[u], 0.f)) : s;
        p[u] += spread * quantile[bits & 0xFFFF];
        bits >>= 16;
      }
    }
  });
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
