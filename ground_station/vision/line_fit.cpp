#include "ground_station/vision/line_fit.hpp"

#include <algorithm>
#include <cmath>

#include "common/median.hpp"

namespace alight::ground_station::vision {

namespace {

// The weighted points' principal axis: through their mean, along the direction of their
// largest second moment.
cv::Vec4f weighted_axis(const std::vector<cv::Point2f>& points, const std::vector<double>& w) {
  double sw = 0, sx = 0, sy = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    sw += w[i];
    sx += w[i] * points[i].x;
    sy += w[i] * points[i].y;
  }
  const double mx = sx / sw, my = sy / sw;
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double dx = points[i].x - mx, dy = points[i].y - my;
    sxx += w[i] * dx * dx;
    sxy += w[i] * dx * dy;
    syy += w[i] * dy * dy;
  }
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  return {static_cast<float>(std::cos(angle)), static_cast<float>(std::sin(angle)),
          static_cast<float>(mx), static_cast<float>(my)};
}

}  // namespace

cv::Vec4f median_line(const std::vector<cv::Point2f>& points, const cv::Point2f& dir) {
  const cv::Point2f normal(-dir.y, dir.x);
  std::vector<float> across;
  across.reserve(points.size());
  for (const auto& p : points) across.push_back(p.dot(normal));
  const cv::Point2f on = normal * common::median(std::move(across));
  return {dir.x, dir.y, on.x, on.y};
}

cv::Vec4f fit_line_huber(const std::vector<cv::Point2f>& points, const cv::Vec4f& start,
                         double huber_c) {
  std::vector<double> w(points.size(), 1.0);
  cv::Vec4f line = start;
  // Each step's line minimises the loss's quadratic bound at the last one, so the loss never
  // grows; a few steps bring it within a thousandth of a pixel on a side's points.
  for (int step = 0; step < 20; ++step) {
    for (size_t i = 0; i < points.size(); ++i) {
      const double d =
          std::abs((points[i].x - line[2]) * line[1] - (points[i].y - line[3]) * line[0]);
      w[i] = d <= huber_c ? 1.0 : huber_c / d;
    }
    const cv::Vec4f next = weighted_axis(points, w);
    // How far the new line is from the old one over the points' extent: the change of its
    // offset at the old line's point and of its direction.
    const double turn =
        std::abs(static_cast<double>(line[0]) * next[1] - static_cast<double>(line[1]) * next[0]);
    const double shift = std::abs((line[2] - next[2]) * next[1] - (line[3] - next[3]) * next[0]);
    line = next;
    if (turn < 1e-5 && shift < 1e-4) break;
  }
  return line;
}

}  // namespace alight::ground_station::vision
