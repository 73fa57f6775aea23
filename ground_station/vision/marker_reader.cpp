#include "ground_station/vision/marker_reader.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace alight::ground_station::vision {

namespace {

// A rotation's bytes (OpenCV's byte list: nbytes for each rotation, one after the other).
uint64_t key(const uint8_t* bytes, int nbytes) {
  uint64_t k = 0;
  for (int i = 0; i < nbytes; ++i) k = (k << 8) | bytes[i];
  return k;
}

}  // namespace

MarkerCodes::MarkerCodes(cv::Ptr<cv::aruco::Dictionary> dictionary, double error_correction_rate)
    : dictionary_(std::move(dictionary)),
      rate_(error_correction_rate),
      exact_(static_cast<int>(dictionary_->maxCorrectionBits * error_correction_rate) == 0) {
  if (!exact_) return;
  const int nbytes = dictionary_->bytesList.cols;
  for (int m = 0; m < dictionary_->bytesList.rows; ++m) {
    for (int r = 0; r < 4; ++r) {
      // emplace keeps the first: the lowest id, and its first rotation, as identify's scan.
      codes_.emplace(key(dictionary_->bytesList.ptr(m) + r * nbytes, nbytes), std::make_pair(m, r));
    }
  }
}

bool MarkerCodes::identify(const cv::Mat& bits, int& id, int& rotation) const {
  if (!exact_) return dictionary_->identify(bits, id, rotation, rate_);
  const cv::Mat bytes = cv::aruco::Dictionary::getByteListFromBits(bits);
  const auto found = codes_.find(key(bytes.ptr(), bytes.cols));
  if (found == codes_.end()) return false;
  id = found->second.first;
  rotation = found->second.second;
  return true;
}

std::optional<MarkerRead> read_marker(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad,
                                      const MarkerCodes& codes,
                                      const cv::aruco::DetectorParameters& params,
                                      cv::Mat& scratch) {
  const cv::aruco::Dictionary& dictionary = codes.dictionary();
  const int bits = dictionary.markerSize;
  const int border = params.markerBorderBits;
  const int cells = bits + 2 * border;
  const int ppc = params.perspectiveRemovePixelPerCell;
  const int size = cells * ppc;
  const float last = static_cast<float>(size - 1);
  const cv::Point2f square[4] = {{0, 0}, {last, 0}, {last, last}, {0, last}};
  const cv::Point2f outline[4] = {quad[0], quad[1], quad[2], quad[3]};
  cv::warpPerspective(gray, scratch, cv::getPerspectiveTransform(outline, square), cv::Size(size, size), cv::INTER_NEAREST,
                      cv::BORDER_REPLICATE);
  cv::Mat cell_bits(cells, cells, CV_8UC1, cv::Scalar(0));
  // Half a cell off each side: the outline's own edge is neither black nor white.
  cv::Scalar mean, stddev;
  cv::meanStdDev(scratch(cv::Rect(ppc / 2, ppc / 2, size - 2 * (ppc / 2), size - 2 * (ppc / 2))), mean, stddev);
  if (stddev[0] < params.minOtsuStdDev) {
    if (mean[0] > 127) cell_bits.setTo(1);
  } else {
    cv::threshold(scratch, scratch, 125, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    const int margin = static_cast<int>(params.perspectiveRemoveIgnoredMarginPerCell * ppc);
    const int inner = ppc - 2 * margin;
    for (int y = 0; y < cells; ++y) {
      for (int x = 0; x < cells; ++x) {
        const cv::Mat c = scratch(cv::Rect(x * ppc + margin, y * ppc + margin, inner, inner));
        cell_bits.at<uint8_t>(y, x) = cv::countNonZero(c) > inner * inner / 2;
      }
    }
  }
  int white_in_border = 0;
  for (int y = 0; y < cells; ++y) {
    for (int x = 0; x < cells; ++x) {
      const bool in_border = y < border || x < border || y >= cells - border || x >= cells - border;
      white_in_border += in_border && cell_bits.at<uint8_t>(y, x);
    }
  }
  if (white_in_border > static_cast<int>(bits * bits * params.maxErroneousBitsInBorderRate)) return std::nullopt;
  int index = 0, rotation = 0;
  const cv::Mat inside = cell_bits(cv::Rect(border, border, bits, bits)).clone();
  if (!codes.identify(inside, index, rotation)) return std::nullopt;
  MarkerRead r;
  r.id = index;
  for (int k = 0; k < 4; ++k) r.corners[static_cast<size_t>(k)] = quad[static_cast<size_t>((k + 4 - rotation) % 4)];
  return r;
}

}  // namespace alight::ground_station::vision
