#pragma once

#include <array>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <optional>

namespace alight::ground_station::vision {

struct MarkerRead {
  int id = 0;
  // The outline's corners, turned so that the first is the marker's top-left (OpenCV's order).
  std::array<cv::Point2f, 4> corners;
};

// Reads the id of the square marker whose outline (clockwise in the image) is `quad`, from
// `gray` itself: the detector searches a smoothed copy of the image for outlines, in which the
// cells of a small marker (under 2 px at 4 m) run into each other. Same rules as OpenCV's own
// reading, with `params`' meaning: the outline warped to perspectiveRemovePixelPerCell pixels a
// cell, Otsu's threshold (or all one colour under minOtsuStdDev), a cell's margin ignored,
// at most maxErroneousBitsInBorderRate of the border white, the dictionary's correction at
// errorCorrectionRate. The warp interpolates (OpenCV's takes the nearest pixel), which reads a
// blurred small marker's cells closer to their centres. `scratch` is reused between calls.
std::optional<MarkerRead> read_marker(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad,
                                      const cv::aruco::Dictionary& dictionary,
                                      const cv::aruco::DetectorParameters& params, cv::Mat& scratch);

}  // namespace alight::ground_station::vision
