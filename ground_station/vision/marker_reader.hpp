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
// `gray` itself: the detector may search a smoothed copy of the image for outlines, in which
// the cells of a small marker run into each other, and tracks markers without a search at all.
// OpenCV 4.6's own reading, rule for rule, with `params`' meaning: the outline warped to
// perspectiveRemovePixelPerCell pixels a cell (nearest pixel: interpolating lost two in five
// of the small inner marker's reads at 1.0-1.1 m on realistic frames), Otsu's threshold (or all
// one colour under minOtsuStdDev), a cell's margin ignored, at most
// maxErroneousBitsInBorderRate of the border white, the dictionary's correction at
// errorCorrectionRate. `scratch` is reused between calls.
std::optional<MarkerRead> read_marker(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad,
                                      const cv::aruco::Dictionary& dictionary,
                                      const cv::aruco::DetectorParameters& params, cv::Mat& scratch);

}  // namespace alight::ground_station::vision
