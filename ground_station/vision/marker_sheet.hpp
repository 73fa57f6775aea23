#pragma once

#include <string>
#include <vector>

#include "common/marker_layout.hpp"

namespace alight::ground_station::vision {

// A print of the marker layout at true scale, as plain geometry in millimetres (origin
// top-left, y down), written out as SVG, PDF or PNG. The layout is drawn on a canvas; each page
// prints a window of it. A plate larger than the paper is printed in tiles, one page each, to
// be cut and laid edge over edge.
struct SheetSquare {
  double x_mm, y_mm, size_mm;  // top-left corner of an axis-aligned square before rotation
  double cx_mm, cy_mm;         // its marker's centre, the rotation's pivot
  double rotation_deg;         // clockwise on the page
};
struct SheetText {
  double x_mm, y_mm, size_mm;
  std::string text;
};
struct SheetLine {
  double x0_mm, y0_mm, x1_mm, y1_mm;
};
struct SheetPage {
  // The canvas's window this page prints, and where the window's top-left lands on the page.
  double window_x_mm = 0, window_y_mm = 0, window_w_mm = 0, window_h_mm = 0;
  double at_x_mm = 0, at_y_mm = 0;
  // On the page, outside the window: its labels, its cut and alignment marks, a 100 mm bar.
  std::vector<SheetText> labels;
  std::vector<SheetLine> marks;
  double scale_bar_x_mm = 0, scale_bar_y_mm = 0;
};
struct MarkerSheet {
  std::string page_name;  // "A3", "letter", ...
  double page_w_mm = 0, page_h_mm = 0;
  int rows = 1, columns = 1;  // of tiles
  double plate_x_mm = 0, plate_y_mm = 0,
         plate_mm = 0;             // on the canvas: the white plate, outlined thinly
  std::vector<SheetSquare> black;  // on the canvas: every black cell
  std::vector<SheetPage> pages;
};

// The paper names --paper takes, as a list for a person ("fit, A4, ..."): ISO A0 to A4,
// letter, legal; "fit" is the smallest ISO A page that holds the plate whole.
std::string paper_names();

// The layout on one page of the paper when it fits there, else in tiles of it (the
// orientation that needs fewer pages). Throws std::invalid_argument for an unknown paper.
MarkerSheet make_marker_sheet(const common::MarkerLayout& layout, const std::string& paper = "fit");

// The file each page goes to: PATH itself for one page or a PDF (one page each), else
// PATH's stem with -1, -2, ... before the extension, in the order of sheet.pages.
std::vector<std::string> sheet_files(const MarkerSheet& sheet, const std::string& path);

// Writes the sheet; the format follows the file's extension (.svg, .pdf or .png). Throws
// std::runtime_error when a file cannot be written or the extension is unknown.
void write_marker_sheet(const MarkerSheet& sheet, const std::string& path, int dpi = 300);

}  // namespace alight::ground_station::vision
