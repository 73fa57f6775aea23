#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace alight::common {

// One square marker of a landing target, in the target frame: origin at the target's centre,
// x and y in the printed plane (x to the right and y up on the page), z out of the page.
struct MarkerSpec {
  int id = 0;
  double side_m = 0;                                   // black outer edge to black outer edge
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  // in the target frame
  double rotation_rad = 0;                             // about the target's z
};

// The landing target: the paper's nested eArUco by default, but any layout
// of markers of one dictionary, nested or side by side.
struct MarkerLayout {
  std::string dictionary = "DICT_4X4_1000";
  int marker_bits = 4;            // data cells per side (4 for the 4X4 dictionaries)
  double quiet_zone_cells = 1.0;  // white margin around the largest marker, in its cells
  std::vector<MarkerSpec> markers;

  // Corners of marker i in the target frame, in OpenCV's order for IPPE_SQUARE: top-left,
  // top-right, bottom-right, bottom-left (as printed).
  std::array<Eigen::Vector3d, 4> corners(size_t i) const;
  const MarkerSpec* find(int id) const;
  // The dictionary as OpenCV's cv::aruco::PREDEFINED_DICTIONARY_NAME value; -1 if unknown.
  int dictionary_id() const;
  // Cell size of marker i (m): its side over (bits + 2 border cells).
  double cell_m(size_t i) const { return markers[i].side_m / (marker_bits + 2); }
  // Half-width of the printed white plate: the largest marker's reach plus the quiet zone.
  double plate_half_width_m() const;
};

MarkerLayout default_earuco_layout();
// Reads a layout file (config/marker_earuco.yaml); throws ConfigError naming the file and the
// key (for example "markers[1].side_m") on a bad value.
MarkerLayout load_marker_layout(const std::string& path);

}  // namespace alight::common
