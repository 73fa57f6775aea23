#pragma once

#include <string>
#include <vector>

namespace alight::ground_station {

struct DetectCommandOptions {
  std::string camera_file;
  std::string layout_file;
  std::vector<std::string> images;
  double altitude_m = -1;             // for the marker choice; < 0: from the largest marker's pose
  std::string selection = "paper";    // paper, hysteresis or joint
};

// `ground_station detect`: one JSON line per image (markers, their corners and poses in the
// camera frame, reprojection errors, the one selected, the time taken). An unreadable or
// wrong-sized image is reported on its line; the others go on. Returns 0 when every image
// could be read.
int run_detect_command(const DetectCommandOptions& o);

struct MarkerCommandOptions {
  std::string layout_file;
  std::string out;  // .svg, .pdf or .png
  int dpi = 300;
  std::string paper = "fit";  // vision::paper_names()
};

// `ground_station marker`: writes a print-ready page of the layout at true scale.
int run_marker_command(const MarkerCommandOptions& o);

struct CalibrateCommandOptions {
  std::string board = "chessboard";  // chessboard or charuco
  int squares_x = 9;
  int squares_y = 7;
  double square_m = 0.025;
  double marker_m = 0.018;
  std::string dictionary = "DICT_4X4_1000";
  std::string out;
  std::vector<std::string> images;
};

// `ground_station calibrate`: the camera calibration from board images, written in OpenCV's
// YAML layout, with the RMS reprojection error printed.
int run_calibrate_command(const CalibrateCommandOptions& o);

}  // namespace alight::ground_station
