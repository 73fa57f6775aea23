#pragma once

#include <array>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <unordered_map>
#include <utility>

namespace alight::ground_station::vision {

// A dictionary's codes looked up as OpenCV's Dictionary::identify does (the first id, in the
// dictionary's order, within the correction of the bits in some rotation; the first rotation at
// the least distance), but in one hash lookup where the correction is 0 (every 4x4 dictionary
// at OpenCV's default errorCorrectionRate): identify compares the bits against every code in
// four rotations, a fifth of the time of tracking a frame with DICT_4X4_1000. With a correction,
// identify itself.
class MarkerCodes {
 public:
  MarkerCodes(cv::Ptr<cv::aruco::Dictionary> dictionary, double error_correction_rate);

  // bits: markerSize x markerSize CV_8UC1 of 0 and 1, the marker's inside as it lies in the
  // image. False when no code is close enough.
  bool identify(const cv::Mat& bits, int& id, int& rotation) const;
  const cv::aruco::Dictionary& dictionary() const { return *dictionary_; }

 private:
  cv::Ptr<cv::aruco::Dictionary> dictionary_;
  double rate_;
  bool exact_;
  std::unordered_map<uint64_t, std::pair<int, int>> codes_;  // a rotation's bytes -> id, rotation
};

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
// `codes`' correction. `scratch` is reused between calls.
std::optional<MarkerRead> read_marker(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad,
                                      const MarkerCodes& codes,
                                      const cv::aruco::DetectorParameters& params,
                                      cv::Mat& scratch);

}  // namespace alight::ground_station::vision
