#include "ground_station/vision/marker_detector.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "common/median.hpp"
#include "ground_station/vision/line_fit.hpp"
#include "ground_station/vision/marker_reader.hpp"

namespace alight::ground_station::vision {

namespace {

double mean_side(const std::array<cv::Point2f, 4>& c) {
  double s = 0;
  for (int k = 0; k < 4; ++k) s += cv::norm(c[k] - c[(k + 1) % 4]);
  return s / 4;
}

bool inside(const std::array<cv::Point2f, 4>& quad, const cv::Point2f& p) {
  const std::vector<cv::Point2f> poly(quad.begin(), quad.end());
  return cv::pointPolygonTest(poly, p, false) > 0;
}

cv::Point2f centre(const std::array<cv::Point2f, 4>& c) { return (c[0] + c[1] + c[2] + c[3]) * 0.25f; }

// Whether two outlines (clockwise, from any corner) are one: every corner within a tenth of a
// side of the other's.
bool same_outline(const std::array<cv::Point2f, 4>& a, const std::array<cv::Point2f, 4>& b) {
  const double tolerance = 0.1 * mean_side(a);
  for (size_t turn = 0; turn < 4; ++turn) {
    bool all = true;
    for (size_t k = 0; k < 4 && all; ++k) all = cv::norm(a[k] - b[(k + turn) % 4]) < tolerance;
    if (all) return true;
  }
  return false;
}

// The image noise's standard deviation, grey levels: the median absolute difference of
// horizontal neighbours (for Gaussian noise of sigma s, 0.954 s), over every fourth row. Edges
// and texture are a small part of the pixels, so the median sees the noise.
double noise_sigma(const cv::Mat& g) {
  std::array<uint32_t, 256> hist{};
  uint32_t n = 0;
  for (int y = 0; y < g.rows; y += 4) {
    const uint8_t* r = g.ptr<uint8_t>(y);
    for (int x = 0; x + 1 < g.cols; ++x) ++hist[static_cast<size_t>(std::abs(r[x + 1] - r[x]))];
    n += static_cast<uint32_t>(std::max(0, g.cols - 1));
  }
  uint32_t below = 0;
  size_t bin = 0;
  while (bin < hist.size() && below + hist[bin] < n / 2) below += hist[bin++];
  const double within = bin < hist.size() && hist[bin] ? (n / 2.0 - below) / hist[bin] : 0;
  return (static_cast<double>(bin) + within) / 0.954;
}

}  // namespace

MarkerDetector::MarkerDetector(const common::MarkerLayout& layout, DetectorParams params)
    : layout_(layout), params_(params), aruco_(cv::aruco::DetectorParameters::create()) {
  if (layout.dictionary_id() < 0) throw std::invalid_argument("unknown ArUco dictionary " + layout.dictionary);
  dictionary_ = cv::aruco::getPredefinedDictionary(layout.dictionary_id());
  // Contour corners only: the refinement below does better than OpenCV's.
  aruco_->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
  // Bits are read from the candidate warped to this many pixels per cell. OpenCV's 4 loses
  // small blurred markers; 8 reads the inner marker in 95% of realistic frames at 0.8 m
  // instead of 70% (and 61% instead of 23% at 1.0 m), for a few microseconds a candidate.
  aruco_->perspectiveRemovePixelPerCell = 8;
  codes_ = std::make_shared<const MarkerCodes>(dictionary_, aruco_->errorCorrectionRate);
}

double smallest_side_px(const common::CameraModel& camera, double side_m, double altitude_m) {
  return 0.7 * std::min(camera.fx, camera.fy) * side_m / altitude_m;
}

void MarkerDetector::detect_in(const cv::Mat& gray, const cv::Rect& area, bool tracked,
                               Detections& out, double largest_side_px) const {
  std::vector<DetectedMarker> found;
  std::vector<std::array<cv::Point2f, 4>> seen;
  // The part of the searched region a pass looks at: all of it, then only where the markers
  // still to be found are placed.
  auto passes = [&](const cv::Mat& searched, const std::vector<int>& windows) {
    cv::Rect pass_area(0, 0, area.width, area.height);
    for (const int window : windows) {
      aruco_->adaptiveThreshWinSizeMin = aruco_->adaptiveThreshWinSizeMax = window;
      // OpenCV's minimum perimeter is a rate of the searched image's largest side, so a small
      // region would let through tiny noise contours, each warped and decoded in vain. It is set
      // here from the smallest side we accept, in pixels, whatever the region's size, less the
      // pixel the contour loses on each side (its corners sit inside the edge).
      aruco_->minMarkerPerimeterRate =
          4 * (params_.min_side_px - 2) / std::max(pass_area.width, pass_area.height);
      // OpenCV finds the outlines (and reads them, in the searched image); every outline, read
      // or not, is read again in the image itself.
      std::vector<int> ids;
      std::vector<std::vector<cv::Point2f>> corners, unread;
      cv::aruco::detectMarkers(searched(pass_area), dictionary_, corners, ids, aruco_, unread);
      corners.insert(corners.end(), unread.begin(), unread.end());
      ++out.threshold_passes;
      read_outlines(gray, corners, area.tl() + pass_area.tl(), seen, found, out);
      if (!params_.stop_when_all_found) continue;
      pass_area =
          (still_to_find(found, gray.size()) - area.tl()) & cv::Rect(0, 0, area.width, area.height);
      if (pass_area.empty()) break;
    }
  };
  const cv::Mat raw = gray(area);
  const bool smooth =
      params_.search_blur_sigma_px > 0 && noise_sigma(raw) >= params_.search_blur_min_noise;
  if (smooth) cv::GaussianBlur(raw, smoothed_, cv::Size(3, 3), params_.search_blur_sigma_px);
  passes(smooth ? smoothed_ : raw,
         tracked ? std::vector<int>{params_.roi_threshold_window} : params_.threshold_windows);
  // Smoothing costs a small smeared marker (a cell of 4 px or less) the outline that the noisy
  // image still has: where a whole-frame search of the smoothed image found nothing, and the
  // marker may be that small, the image itself is searched too.
  const bool may_be_small =
      largest_side_px <= 0 || largest_side_px < params_.unsmoothed_below_side_px;
  if (smooth && !tracked && found.empty() && may_be_small) {
    passes(raw, params_.unsmoothed_windows);
  }
  // One copy per id: two copies of one id are a misread (a tiny 979 read as 190, 3 bits away)
  // or a second print in view. Keep the copy that fits the layout best: the larger one, which
  // is also the one the other markers nest in.
  std::sort(found.begin(), found.end(), [](const DetectedMarker& a, const DetectedMarker& b) { return a.side_px > b.side_px; });
  std::vector<DetectedMarker> kept;
  for (const auto& m : found) {
    bool duplicate = false;
    for (const auto& k : kept) duplicate = duplicate || k.id == m.id;
    if (duplicate) {
      ++out.rejected_inconsistent;
      continue;
    }
    kept.push_back(m);
  }
  // A marker the layout nests inside a larger one must lie inside that one when both are seen.
  std::vector<DetectedMarker> consistent;
  for (const auto& m : kept) {
    bool ok = true;
    const auto& spec = layout_.markers[m.layout_index];
    for (const auto& other : kept) {
      const auto& ospec = layout_.markers[other.layout_index];
      const bool nested_in_other = ospec.side_m > spec.side_m &&
                                   (spec.center_m - ospec.center_m).cwiseAbs().maxCoeff() < ospec.side_m / 2;
      if (nested_in_other && !inside(other.corners, centre(m.corners))) ok = false;
    }
    if (ok) {
      consistent.push_back(m);
    } else {
      ++out.rejected_inconsistent;
    }
  }
  out.markers = std::move(consistent);
}

void MarkerDetector::read_outlines(const cv::Mat& gray,
                                   const std::vector<std::vector<cv::Point2f>>& outlines,
                                   const cv::Point& offset,
                                   std::vector<std::array<cv::Point2f, 4>>& seen,
                                   std::vector<DetectedMarker>& found, Detections& out) const {
  for (const auto& outline : outlines) {
    std::array<cv::Point2f, 4> quad;
    for (size_t c = 0; c < 4; ++c) quad[c] = outline[c] + cv::Point2f(offset);
    // Another threshold window's pass traced the same edges: read (and counted) once.
    bool again = false;
    for (const auto& s : seen) again = again || same_outline(s, quad);
    if (again) continue;
    const auto read = read_marker(gray, quad, *codes_, *aruco_, cell_scratch_);
    if (!read) continue;
    size_t index = layout_.markers.size();
    for (size_t i = 0; i < layout_.markers.size(); ++i) {
      if (layout_.markers[i].id == read->id) index = i;
    }
    if (index == layout_.markers.size()) {
      seen.push_back(quad);
      ++out.ignored_ids;
      continue;
    }
    DetectedMarker m;
    m.id = read->id;
    m.layout_index = index;
    m.corners = read->corners;
    m.side_px = mean_side(m.corners);
    if (m.side_px < params_.min_side_px || near_border(m, gray.size(), params_.border_margin_px) ||
        cut_by_border(gray, m)) {
      seen.push_back(quad);
      ++(m.side_px < params_.min_side_px ? out.rejected_small : out.rejected_at_border);
      continue;
    }
    refine(gray, m);
    // A marker whose sides could not be refined from this outline (its corners are the
    // contour's, a pixel or more off) is read again from another pass's, and that copy
    // replaces it if it refines.
    if (settled(m)) seen.push_back(quad);
    const auto copy = std::find_if(found.begin(), found.end(), [&](const DetectedMarker& f) {
      return f.id == m.id && !f.refined && same_outline(f.corners, m.corners);
    });
    if (copy == found.end()) {
      found.push_back(m);
    } else if (m.refined) {
      *copy = m;
    }
  }
}

bool MarkerDetector::settled(const DetectedMarker& m) const {
  return m.refined || params_.refinement == CornerRefinement::kNone;
}

void MarkerDetector::refine(const cv::Mat& gray, DetectedMarker& m) const {
  switch (params_.refinement) {
    case CornerRefinement::kNone:
      m.refined = false;
      break;
    case CornerRefinement::kSubpix:
      refine_subpix(gray, m);
      m.refined = true;
      break;
    case CornerRefinement::kEdgeLines: {
      // The edge search reaches half a cell either side of the contour (as little as 1.5 px
      // on a small marker), and a contour a pixel inside the edge puts the edge near the end
      // of that window, where its peak is poorly placed: the corners are refined again from
      // where they went while that settles them (each move under half the one before).
      // Where it does not (a smeared edge), the first refinement stands.
      auto moved = [](const std::array<cv::Point2f, 4>& a, const std::array<cv::Point2f, 4>& b) {
        double d = 0;
        for (size_t c = 0; c < 4; ++c) d = std::max(d, static_cast<double>(cv::norm(a[c] - b[c])));
        return d;
      };
      const auto contour = m.corners;
      m.refined = refine_edges(gray, m);
      double last = moved(contour, m.corners);
      for (int again = 0; again < 2 && m.refined && last >= 0.25; ++again) {
        DetectedMarker next = m;
        if (!refine_edges(gray, next)) break;
        const double step = moved(m.corners, next.corners);
        if (step > 0.5 * last) break;
        m = next;
        last = step;
      }
      break;
    }
  }
}

cv::Rect MarkerDetector::still_to_find(const std::vector<DetectedMarker>& found,
                                       const cv::Size& size) const {
  const cv::Rect image(0, 0, size.width, size.height);
  if (found.empty()) return image;
  // The largest marker found places the others through the layout: an affine map of the
  // target's plane, fitted to its corners by least squares. (A homography's perspective
  // terms, fitted to one small pixel-rounded outline, threw a large marker tens of pixels off.)
  const DetectedMarker& ref = *std::max_element(
      found.begin(), found.end(),
      [](const DetectedMarker& a, const DetectedMarker& b) { return a.side_px < b.side_px; });
  const auto plane = layout_.corners(ref.layout_index);
  cv::Matx<double, 8, 6> A = cv::Matx<double, 8, 6>::zeros();
  cv::Vec<double, 8> b;
  for (int k = 0; k < 4; ++k) {
    for (int row = 0; row < 2; ++row) {
      A(2 * k + row, 3 * row) = plane[static_cast<size_t>(k)].x();
      A(2 * k + row, 3 * row + 1) = plane[static_cast<size_t>(k)].y();
      A(2 * k + row, 3 * row + 2) = 1;
    }
    b(2 * k) = ref.corners[static_cast<size_t>(k)].x;
    b(2 * k + 1) = ref.corners[static_cast<size_t>(k)].y;
  }
  cv::Vec<double, 6> affine;
  cv::solve(A, b, affine, cv::DECOMP_SVD);
  // The next pass's threshold must see the marker's surroundings as a whole-frame pass does.
  const int widest =
      *std::max_element(params_.threshold_windows.begin(), params_.threshold_windows.end());
  cv::Rect region;
  for (size_t i = 0; i < layout_.markers.size(); ++i) {
    bool have = false;
    for (const auto& m : found) have = have || (m.layout_index == i && settled(m));
    if (have) continue;
    DetectedMarker predicted;
    const auto corners = layout_.corners(i);
    for (size_t k = 0; k < 4; ++k) {
      const double x = corners[k].x(), y = corners[k].y();
      predicted.corners[k] =
          cv::Point2f(static_cast<float>(affine[0] * x + affine[1] * y + affine[2]),
                      static_cast<float>(affine[3] * x + affine[4] * y + affine[5]));
    }
    // Off by the reference's pixel of rounding, scaled up with the size, and by the
    // perspective an affine map leaves out: it may be found if it is nearly large enough, or
    // nearly inside the image.
    const double side = mean_side(predicted.corners);
    const double slack = 1.5 * side / ref.side_px + 0.05 * side;
    if (side + slack < params_.min_side_px ||
        near_border(predicted, size, params_.border_margin_px - slack))
      continue;
    const std::vector<cv::Point2f> pts(predicted.corners.begin(), predicted.corners.end());
    const int grow = static_cast<int>(std::ceil(slack)) + widest + 2;
    const cv::Rect box = cv::boundingRect(pts);
    region |= cv::Rect(box.x - grow, box.y - grow, box.width + 2 * grow, box.height + 2 * grow);
  }
  return region & image;
}

bool MarkerDetector::near_border(const DetectedMarker& m, const cv::Size& size, double margin_px) const {
  const float b = static_cast<float>(margin_px);
  for (const auto& c : m.corners) {
    if (c.x < b || c.y < b || c.x > size.width - 1 - b || c.y > size.height - 1 - b) return true;
  }
  return false;
}

bool MarkerDetector::cut_by_border(const cv::Mat& gray, const DetectedMarker& m) const {
  // When the image border cuts a corner off, the contour is a pentagon and the quad fitted to
  // it can put that corner well inside the image, off the true edges. Such a marker's black
  // border runs into the image border: look at the image-border pixels within half a cell
  // outside the quad (its quiet zone) for the black border's grey level.
  const float cell = static_cast<float>(m.side_px / (layout_.marker_bits + 2));
  const cv::Point2f c = centre(m.corners);
  std::vector<cv::Point2f> expanded;
  for (const auto& p : m.corners) {
    const cv::Point2f d = p - c;
    expanded.push_back(p + d * (0.5f * cell * 1.4142f / static_cast<float>(cv::norm(d))));
  }
  const cv::Rect box = cv::boundingRect(expanded);
  if (box.x > 0 && box.y > 0 && box.br().x < gray.cols && box.br().y < gray.rows) return false;
  // The black border's level, half a cell inside each side's middle.
  float black = 0;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2f mid = (m.corners[k] + m.corners[(k + 1) % 4]) * 0.5f;
    const cv::Point2f in = mid + (c - mid) * (0.5f * cell / static_cast<float>(cv::norm(c - mid)));
    black += gray.at<uint8_t>(std::clamp(static_cast<int>(in.y), 0, gray.rows - 1), std::clamp(static_cast<int>(in.x), 0, gray.cols - 1));
  }
  black /= 4;
  // The white it sits on: the quad's outside, half a cell out, where that is in the image.
  float white = 0;
  int n_white = 0;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2f mid = (m.corners[k] + m.corners[(k + 1) % 4]) * 0.5f;
    const cv::Point2f out = mid + (mid - c) * (0.5f * cell / static_cast<float>(cv::norm(c - mid)));
    if (out.x >= 0 && out.y >= 0 && out.x < gray.cols && out.y < gray.rows) {
      white += gray.at<uint8_t>(static_cast<int>(out.y), static_cast<int>(out.x));
      ++n_white;
    }
  }
  const float threshold = n_white ? 0.5f * (black + white / static_cast<float>(n_white)) : black + 40;
  // The image-border pixels inside the (convex) expanded quad: on each border line, the span
  // between the quad's crossings of it.
  auto dark_on = [&](bool row, int at) {
    float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
    for (size_t k = 0; k < 4; ++k) {
      const cv::Point2f& p = expanded[k];
      const cv::Point2f& q = expanded[(k + 1) % 4];
      const float pa = row ? p.y : p.x, qa = row ? q.y : q.x;  // across the border line
      const float pb = row ? p.x : p.y, qb = row ? q.x : q.y;  // along it
      const float c = static_cast<float>(at);
      if ((pa - c) * (qa - c) > 0 || pa == qa) continue;
      const float b = pb + (c - pa) * (qb - pb) / (qa - pa);
      lo = std::min(lo, b);
      hi = std::max(hi, b);
    }
    const int end = row ? gray.cols : gray.rows;
    for (int i = std::max(0, static_cast<int>(std::ceil(lo))); i <= std::min(end - 1, static_cast<int>(std::floor(hi))); ++i) {
      if ((row ? gray.at<uint8_t>(at, i) : gray.at<uint8_t>(i, at)) < threshold) return true;
    }
    return false;
  };
  return dark_on(true, 0) || dark_on(true, gray.rows - 1) || dark_on(false, 0) || dark_on(false, gray.cols - 1);
}

void MarkerDetector::refine_subpix(const cv::Mat& gray, DetectedMarker& m) const {
  const double cell_px = m.side_px / (layout_.marker_bits + 2);
  const int half = std::clamp(static_cast<int>(std::lround(params_.subpix_window_cells * cell_px)), params_.subpix_min_px,
                              params_.subpix_max_px);
  std::vector<cv::Point2f> pts(m.corners.begin(), m.corners.end());
  cv::cornerSubPix(gray, pts, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::MAX_ITER | cv::TermCriteria::EPS, 30, 0.01));
  for (int c = 0; c < 4; ++c) {
    // A corner that wandered more than its window is not trusted.
    if (cv::norm(pts[c] - m.corners[c]) <= half) m.corners[c] = pts[c];
  }
  m.side_px = mean_side(m.corners);
}

namespace {

// Bilinear grey level at (x, y); the caller keeps (x, y) inside the image.
float sample(const cv::Mat& g, float x, float y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = x - x0, fy = y - y0;
  const uint8_t* r0 = g.ptr<uint8_t>(y0);
  const uint8_t* r1 = g.ptr<uint8_t>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

}  // namespace

bool MarkerDetector::refine_edges(const cv::Mat& gray, DetectedMarker& m, float reach_px) const {
  // Along each side, away from the corners, find where the grey level changes fastest across
  // the side (the edge, whatever the blur), to a fraction of a pixel; fit a line through those
  // points; the refined corners are where adjacent sides' lines meet.
  const float cell = static_cast<float>(m.side_px / (layout_.marker_bits + 2));
  const float reach = reach_px > 0 ? reach_px : std::clamp(0.5f * cell, 1.5f, 4.0f);
  // A wide search (a tracked marker's) only brings the corners within the default reach, for
  // the fine one to finish: a sixteenth of its reach a step, fewer points along each side.
  const bool wide = reach > 4.0f;
  const float step = wide ? reach / 16 : 0.25f;
  const int n_along = wide ? 12 : std::clamp(static_cast<int>(m.side_px / 2), 6, 40);
  std::array<cv::Vec4f, 4> lines;
  std::vector<float> levels, grad;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2f a = m.corners[k], b = m.corners[(k + 1) % 4];
    cv::Point2f dir = b - a;
    const float len = static_cast<float>(cv::norm(dir));
    if (len < 4) return false;
    dir /= len;
    const cv::Point2f normal(-dir.y, dir.x);
    std::vector<cv::Point2f> edge;
    for (int i = 0; i < n_along; ++i) {
      const float t = 0.15f + 0.7f * (static_cast<float>(i) + 0.5f) / static_cast<float>(n_along);
      const cv::Point2f p = a + dir * (t * len);
      const int steps = static_cast<int>(2 * reach / step) + 1;
      float best = 0, prev = 0, before = 0;
      int best_i = -1;
      // Step j's gradient is the difference of the levels half a step either side of it, so
      // the levels are sampled once each, from half a step before the first step to half a
      // step after the last (both in the image, and so all between).
      auto at = [&](int j) { return p + normal * (-reach + step * static_cast<float>(j) - step / 2); };
      auto in_image = [&](const cv::Point2f& q) { return q.x >= 0 && q.y >= 0 && q.x < gray.cols - 1 && q.y < gray.rows - 1; };
      // Levels first..last are sampled. A wide search whose reach leaves the image (a large
      // marker near its border) looks in the part inside; a fine one skips the point.
      int first = 0, last = steps;
      if (!in_image(at(first)) || !in_image(at(last))) {
        if (!wide) continue;
        while (first < last && !in_image(at(first))) ++first;
        while (last > first && !in_image(at(last))) --last;
        if (last - first < 4) continue;
      }
      levels.assign(static_cast<size_t>(steps) + 1, 0.f);
      grad.assign(static_cast<size_t>(steps), 0.f);
      for (int j = first; j <= last; ++j) {
        const cv::Point2f q = at(j);
        levels[static_cast<size_t>(j)] = sample(gray, q.x, q.y);
      }
      for (int j = first; j < last; ++j) {
        grad[static_cast<size_t>(j)] = std::abs(levels[static_cast<size_t>(j) + 1] - levels[static_cast<size_t>(j)]);
      }
      for (int j = first + 1; j + 1 < last; ++j) {
        if (grad[static_cast<size_t>(j)] > best) {
          best = grad[static_cast<size_t>(j)];
          best_i = j;
        }
      }
      if (best_i < 1) continue;
      before = grad[static_cast<size_t>(best_i - 1)];
      prev = grad[static_cast<size_t>(best_i + 1)];
      // The window's first and last gradients are not candidates, only neighbours: where one
      // is the largest, the edge lies at or past the window's end, and the parabola's vertex
      // would be thrown anywhere along the normal (hundreds of pixels, on a side with no edge
      // in reach).
      if (before > best || prev > best) continue;
      // Parabola through the three samples around the maximum.
      const float denom = before - 2 * best + prev;
      const float offset = denom < 0 ? 0.5f * (before - prev) / denom : 0.f;
      edge.push_back(p + normal * (-reach + step * (static_cast<float>(best_i) + offset)));
    }
    if (edge.size() < 4) return false;
    // Huber's weights keep a stray point (noise, a neighbouring edge) from pulling the line;
    // the wide search's line only needs to bring the fine one within its reach. Half a pixel,
    // not the 1.345 of OpenCV's default, for edge points that scatter by 0.1-0.5 px: nearer the
    // true line than cv::fitLine's Huber with or without strays (vision_test's LineFit). It
    // starts along the side the points were looked for from, through their median offset,
    // which the strays do not pull as they pull least squares.
    if (wide) {
      cv::fitLine(edge, lines[k], cv::DIST_L2, 0, 0.01, 0.01);
    } else {
      lines[k] = fit_line_huber(edge, median_line(edge, dir), 0.5);
      // An edge's points lie along its line within a fraction of a pixel; points scattered
      // over the search window are the noise of a side with no edge in reach (a contour that
      // traced something else), whose line would put the corners anywhere.
      std::vector<float> off;
      for (const auto& e : edge)
        off.push_back(
            std::abs((e.x - lines[k][2]) * lines[k][1] - (e.y - lines[k][3]) * lines[k][0]));
      if (common::median(std::move(off)) > 1.0f) return false;
    }
  }
  std::array<cv::Point2f, 4> refined;
  for (int k = 0; k < 4; ++k) {
    // Corner k is where side k-1 (ending at it) meets side k (starting at it).
    const cv::Vec4f& l1 = lines[(k + 3) % 4];
    const cv::Vec4f& l2 = lines[k];
    const float det = l1[0] * l2[1] - l1[1] * l2[0];
    if (std::abs(det) < 1e-3f) return false;
    const float dx = l2[2] - l1[2], dy = l2[3] - l1[3];
    const float s1 = (dx * l2[1] - dy * l2[0]) / det;
    refined[k] = cv::Point2f(l1[2] + s1 * l1[0], l1[3] + s1 * l1[1]);
  }
  DetectedMarker moved = m;
  moved.corners = refined;
  // Two sides' lines meet at the true corner. At the border, for a contour that reaches it
  // too, means that the border cut the marker and the contour's corner is wrong: report it so.
  // At the border for a contour well inside the image (a cut one whose contour stops short of
  // the border is cut_by_border's), or inside but more than a cell from the contour's corner,
  // means the refinement went wrong (a smeared, dim, noisy edge): keep the contour's corners.
  if (near_border(moved, gray.size(), params_.border_margin_px)) {
    if (near_border(m, gray.size(), params_.border_margin_px + std::min(cell, 4.f))) m.corners = refined;
    return false;
  }
  for (int k = 0; k < 4; ++k) {
    if (cv::norm(refined[k] - m.corners[k]) > cell) return false;
  }
  m.corners = refined;
  m.side_px = mean_side(m.corners);
  return true;
}

bool MarkerDetector::follow(const cv::Mat& gray, DetectedMarker& m) const {
  const float cell = static_cast<float>(m.side_px / (layout_.marker_bits + 2));
  // From as far as the marker may have moved, then again as a search's refinement would, so
  // that a followed marker's corners are what a search would have found.
  const float reach = std::max(1.5f, static_cast<float>(params_.track_reach_cells) * cell);
  const int id = m.id;
  // (A refinement that ends within the border margin is not taken, so only the cut rule is left.)
  if (!refine_edges(gray, m, reach) || !refine_edges(gray, m) || cut_by_border(gray, m)) return false;
  m.refined = true;
  const auto read = read_marker(gray, m.corners, *codes_, *aruco_, cell_scratch_);
  return read && read->id == id && read->corners[0] == m.corners[0];
}

cv::Rect MarkerDetector::around(const cv::Rect& r, const cv::Size& size) const {
  const int mx = static_cast<int>(r.width * params_.roi_margin);
  const int my = static_cast<int>(r.height * params_.roi_margin);
  cv::Rect roi(r.x - mx, r.y - my, r.width + 2 * mx, r.height + 2 * my);
  if (roi.width < params_.roi_min_px) roi = cv::Rect(roi.x - (params_.roi_min_px - roi.width) / 2, roi.y, params_.roi_min_px, roi.height);
  if (roi.height < params_.roi_min_px) roi = cv::Rect(roi.x, roi.y - (params_.roi_min_px - roi.height) / 2, roi.width, params_.roi_min_px);
  return roi & cv::Rect(0, 0, size.width, size.height);
}

bool MarkerDetector::touches_edge(const DetectedMarker& m, const cv::Rect& roi) {
  for (const auto& c : m.corners) {
    if (c.x < roi.x + 2 || c.y < roi.y + 2 || c.x > roi.br().x - 3 || c.y > roi.br().y - 3) return true;
  }
  return false;
}

void MarkerDetector::finish(const cv::Mat& gray, Detections& out) const {
  std::vector<DetectedMarker> inside;
  for (const auto& m : out.markers) {
    // The sides' lines meet at the true corners: a marker cut by the border has a refined
    // corner outside the image even when its contour's corner was inside.
    if (near_border(m, gray.size(), params_.border_margin_px)) {
      ++out.rejected_at_border;
    } else {
      inside.push_back(m);
    }
  }
  out.markers = std::move(inside);
  out.region = {};
  for (const auto& m : out.markers) {
    const std::vector<cv::Point2f> pts(m.corners.begin(), m.corners.end());
    out.region |= cv::boundingRect(pts);
  }
}

std::optional<Detections> MarkerDetector::track(const cv::Mat& gray, const Detections& previous) const {
  Detections out;
  out.tracked = true;
  out.frames_since_search = previous.frames_since_search + 1;
  cv::Rect lost;
  for (const auto& was : previous.markers) {
    DetectedMarker m = was;
    for (size_t c = 0; c < 4; ++c) m.corners[c] += was.motion[c];
    const bool leaving = near_border(m, gray.size(), params_.border_margin_px);
    if (follow(gray, m)) {
      out.markers.push_back(m);
    } else if (leaving) {
      // Its motion takes it past the border, which cuts it: a search would reject it too.
      ++out.rejected_at_border;
    } else {
      const std::vector<cv::Point2f> pts(was.corners.begin(), was.corners.end());
      lost |= cv::boundingRect(pts);
    }
  }
  // Every marker lost was leaving the view: a search now could only reject them too, and the
  // next frame, with nothing to track, searches the whole frame for whatever came into view.
  if (out.markers.empty()) return lost.area() > 0 ? std::nullopt : std::optional<Detections>(out);
  if (lost.area() > 0) {
    // One marker lost while another was followed: a small one that moved further than its
    // reach, or one that the border now cuts. Its own neighbourhood is searched, not the frame.
    Detections local;
    const cv::Rect roi = around(lost, gray.size());
    detect_in(gray, roi, true, local);
    finish(gray, local);
    for (const auto& m : local.markers) {
      bool known = touches_edge(m, roi);
      for (const auto& k : out.markers) known = known || k.id == m.id;
      if (!known) out.markers.push_back(m);
    }
    out.ignored_ids += local.ignored_ids;
    out.rejected_small += local.rejected_small;
    out.rejected_at_border += local.rejected_at_border;
    out.rejected_inconsistent += local.rejected_inconsistent;
    out.threshold_passes += local.threshold_passes;
  }
  // Largest first, as a search gives them.
  std::sort(out.markers.begin(), out.markers.end(), [](const DetectedMarker& a, const DetectedMarker& b) { return a.side_px > b.side_px; });
  for (const auto& m : out.markers) {
    const std::vector<cv::Point2f> pts(m.corners.begin(), m.corners.end());
    out.region |= cv::boundingRect(pts);
  }
  return out;
}

void MarkerDetector::note_motion(const Detections* previous, Detections& out) {
  for (auto& m : out.markers) {
    m.motion = {};
    if (!previous) continue;
    for (const auto& was : previous->markers) {
      if (was.id != m.id) continue;
      std::array<cv::Point2f, 4> d;
      double largest = 0;
      for (size_t c = 0; c < 4; ++c) {
        d[c] = m.corners[c] - was.corners[c];
        largest = std::max(largest, static_cast<double>(cv::norm(d[c])));
      }
      // Half a side in a frame is not a motion to go on with (a misread, or a jump).
      if (largest < 0.5 * m.side_px) m.motion = d;
    }
  }
}

Detections MarkerDetector::detect(const cv::Mat& gray, const std::optional<cv::Rect>& roi_hint,
                                  const Detections* previous, double largest_side_px) const {
  Detections out = search_or_track(gray, roi_hint, previous, largest_side_px);
  note_motion(previous, out);
  return out;
}

Detections MarkerDetector::search_or_track(const cv::Mat& gray,
                                           const std::optional<cv::Rect>& roi_hint,
                                           const Detections* previous,
                                           double largest_side_px) const {
  if (params_.track && params_.refinement == CornerRefinement::kEdgeLines && previous && !previous->markers.empty() &&
      previous->frames_since_search + 1 < params_.search_every) {
    if (auto tracked = track(gray, *previous)) return *std::move(tracked);
  }
  Detections out;
  const cv::Rect full(0, 0, gray.cols, gray.rows);
  if (params_.use_roi && roi_hint && roi_hint->area() > 0) {
    const cv::Rect roi = around(*roi_hint, gray.size());
    if (roi.area() > 0 && roi != full) {
      out.used_roi = true;
      detect_in(gray, roi, true, out);
      // Markers touching the ROI's edge may be cut: search the whole frame to be sure.
      bool cut = false;
      for (const auto& m : out.markers) cut = cut || touches_edge(m, roi);
      if (out.markers.empty() || cut) {
        const int passes = out.threshold_passes;
        out = Detections{};
        out.used_roi = out.fell_back = true;
        out.threshold_passes = passes;
      }
    }
  }
  if (!out.used_roi || out.fell_back) detect_in(gray, full, false, out, largest_side_px);
  finish(gray, out);
  return out;
}

}  // namespace alight::ground_station::vision
