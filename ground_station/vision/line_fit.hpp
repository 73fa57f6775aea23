#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace alight::ground_station::vision {

// The line through `points` that minimises Huber's loss of their distances to it (quadratic
// within huber_c px, linear beyond: a stray point pulls it little), as (vx, vy, x0, y0) like
// cv::fitLine: a unit direction and a point on the line. Reweighted least squares from `start`
// until the line stops moving. cv::fitLine's DIST_HUBER runs such steps from 20 random starts
// of up to 30 iterations each (and keeps the iterate nearest the points in absolute distance):
// on a marker's side, that was half of the time it takes to track a marker.
cv::Vec4f fit_line_huber(const std::vector<cv::Point2f>& points, const cv::Vec4f& start,
                         double huber_c);

// `start` for points found along a side of direction `dir` (a unit vector): the line of that
// direction through the points' median offset across it.
cv::Vec4f median_line(const std::vector<cv::Point2f>& points, const cv::Point2f& dir);

}  // namespace alight::ground_station::vision
