#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/camera_model.hpp"

namespace alight::ground_station::vision {

enum class BoardKind { kChessboard, kCharuco };

struct BoardSpec {
  BoardKind kind = BoardKind::kChessboard;
  int squares_x = 9;           // squares along the board's width (chessboard: inner corners + 1)
  int squares_y = 7;
  double square_m = 0.025;     // side of one square, measured on the print
  double marker_m = 0.018;     // ChArUco: side of the markers in the white squares
  std::string dictionary = "DICT_4X4_1000";  // ChArUco
};

struct CalibrationResult {
  common::CameraModel camera;
  double rms_reprojection_px = 0;
  size_t images_used = 0;
  std::vector<std::string> skipped;  // "file: reason"
};

// Finds the board in each image (sub-pixel corners), then cv::calibrateCamera (or its ChArUco
// form) with the five-coefficient distortion model. Throws std::runtime_error when fewer than
// `min_images` views of the board were found, or the images differ in size.
CalibrationResult calibrate(const std::vector<std::pair<std::string, cv::Mat>>& images, const BoardSpec& board,
                            size_t min_images = 5);

// Writes the calibration as cv::FileStorage YAML (the layout load_camera_model reads), with the
// RMS reprojection error and the board as comments-by-key.
void write_calibration(const CalibrationResult& r, const BoardSpec& board, const std::string& path);
// The keys every calibration file has (the camera, the fit's RMS error, the views it took),
// into a file open for writing; the caller adds what the calibration was made from.
void write_camera_keys(cv::FileStorage& fs, const CalibrationResult& r);

}  // namespace alight::ground_station::vision
