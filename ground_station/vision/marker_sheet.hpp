#pragma once

#include <string>
#include <vector>

#include "common/marker_layout.hpp"

namespace alight::ground_station::vision {

// A print of the marker layout at true scale, as plain geometry (millimetres on the page,
// origin top-left, y down), written out as SVG, PDF or PNG.
struct SheetSquare {
  double x_mm, y_mm, size_mm;  // top-left corner of an axis-aligned square before rotation
  double cx_mm, cy_mm;         // its marker's centre, the rotation's pivot
  double rotation_deg;         // clockwise on the page
};
struct SheetText {
  double x_mm, y_mm, size_mm;
  std::string text;
};
struct MarkerSheet {
  double width_mm = 0, height_mm = 0;
  std::string page_name;                 // "A3", ...
  double plate_x_mm = 0, plate_y_mm = 0, plate_mm = 0;  // the white plate, outlined thinly
  std::vector<SheetSquare> black;        // every black cell
  std::vector<SheetText> labels;
  double scale_bar_x_mm = 0, scale_bar_y_mm = 0;  // a 100 mm bar
};

MarkerSheet make_marker_sheet(const common::MarkerLayout& layout);

// Writes the sheet; the format follows the file's extension (.svg, .pdf or .png). Throws
// std::runtime_error when the file cannot be written or the extension is unknown.
void write_marker_sheet(const MarkerSheet& sheet, const std::string& path, int dpi = 300);

}  // namespace alight::ground_station::vision
