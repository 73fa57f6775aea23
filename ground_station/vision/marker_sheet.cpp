#include "ground_station/vision/marker_sheet.hpp"

#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

namespace alight::ground_station::vision {

namespace {

struct Paper {
  const char* name;
  double w_mm, h_mm;  // portrait
};
// ISO 216's A series first, smallest first ("fit" takes the first that holds the plate).
constexpr Paper kPapers[] = {{"A4", 210, 297},       {"A3", 297, 420},  {"A2", 420, 594},
                             {"A1", 594, 841},       {"A0", 841, 1189}, {"letter", 215.9, 279.4},
                             {"legal", 215.9, 355.6}};
constexpr size_t kIsoPapers = 5;

// A whole page: the plate 15 mm from the top, centred, with 40 mm below for the labels and the
// scale bar.
constexpr double kPlateMarginMm = 15, kTextBandMm = 40;
// A tile: 10 mm margins (most printers' unprintable edge is under 5 mm), the labels and the
// bar in a band under the window, and each window running this far past its neighbour's cut
// edge, for the glue and to lay the squares over each other.
constexpr double kTileMarginMm = 10, kTileBandMm = 28, kOverlapMm = 10, kTickMm = 5;

std::string marker_sizes(const common::MarkerLayout& layout) {
  std::string sizes = layout.dictionary + " ";
  for (size_t i = 0; i < layout.markers.size(); ++i) {
    char b[96];
    std::snprintf(b, sizeof b, "%s id %d: %.1f mm", i == 0 ? "" : ",", layout.markers[i].id,
                  1000 * layout.markers[i].side_m);
    sizes += b;
  }
  return sizes;
}

void draw_cells(const common::MarkerLayout& layout, double ox, double oy, MarkerSheet& s) {
  const auto dict = cv::aruco::getPredefinedDictionary(layout.dictionary_id());
  const int cells = layout.marker_bits + 2;
  for (const auto& m : layout.markers) {
    cv::Mat bits;
    cv::aruco::drawMarker(dict, m.id, cells, bits, 1);  // one pixel a cell
    const double cell = 1000 * m.side_m / cells;
    const double cx = ox + 1000 * m.center_m.x(), cy = oy - 1000 * m.center_m.y();
    for (int r = 0; r < cells; ++r) {
      for (int c = 0; c < cells; ++c) {
        if (bits.at<uint8_t>(r, c) >= 128) continue;
        // Target y is up, page y is down; the target's counter-clockwise rotation is clockwise
        // negative on the page.
        s.black.push_back({cx - 500 * m.side_m + c * cell, cy - 500 * m.side_m + r * cell, cell, cx, cy,
                           -m.rotation_rad * 180 / M_PI});
      }
    }
  }
}

// Ticks in the margin, outside the window, on the line x = at (vertical) or y = at.
void ticks(SheetPage& p, bool vertical, double at) {
  if (vertical) {
    p.marks.push_back({at, p.at_y_mm - 1 - kTickMm, at, p.at_y_mm - 1});
    p.marks.push_back(
        {at, p.at_y_mm + p.window_h_mm + 1, at, p.at_y_mm + p.window_h_mm + 1 + kTickMm});
  } else {
    p.marks.push_back({p.at_x_mm - 1 - kTickMm, at, p.at_x_mm - 1, at});
    p.marks.push_back(
        {p.at_x_mm + p.window_w_mm + 1, at, p.at_x_mm + p.window_w_mm + 1 + kTickMm, at});
  }
}

MarkerSheet whole_page(const common::MarkerLayout& layout, const std::string& name, double w,
                       double h) {
  MarkerSheet s;
  s.page_name = name;
  s.page_w_mm = w;
  s.page_h_mm = h;
  s.plate_mm = 2000 * layout.plate_half_width_m();
  s.plate_x_mm = (w - s.plate_mm) / 2;
  s.plate_y_mm = kPlateMarginMm;
  draw_cells(layout, s.plate_x_mm + s.plate_mm / 2, s.plate_y_mm + s.plate_mm / 2, s);
  SheetPage p;
  p.window_w_mm = w;
  p.window_h_mm = h;
  const double text_y = s.plate_y_mm + s.plate_mm + 10;
  p.labels.push_back({s.plate_x_mm, text_y, 4.5, marker_sizes(layout)});
  p.labels.push_back({s.plate_x_mm, text_y + 7, 3.5,
                      "Print at 100% (no fit to page). Check: the bar below must measure 100 mm. "
                      "Keep the white margin: the outer marker is not detected without it."});
  p.scale_bar_x_mm = s.plate_x_mm;
  p.scale_bar_y_mm = text_y + 14;
  p.labels.push_back({s.plate_x_mm + 105, text_y + 18, 3.5, "100 mm"});
  s.pages.push_back(std::move(p));
  return s;
}

MarkerSheet tiles(const common::MarkerLayout& layout, const Paper& paper) {
  MarkerSheet s;
  s.page_name = paper.name;
  s.plate_mm = 2000 * layout.plate_half_width_m();
  // Portrait, or landscape where that takes fewer pages.
  int best = 0;
  for (const auto& [w, h] :
       {std::pair{paper.w_mm, paper.h_mm}, std::pair{paper.h_mm, paper.w_mm}}) {
    const int columns =
        static_cast<int>(std::ceil(s.plate_mm / (w - 2 * kTileMarginMm - kOverlapMm)));
    const int rows = static_cast<int>(
        std::ceil(s.plate_mm / (h - 2 * kTileMarginMm - kTileBandMm - kOverlapMm)));
    if (best == 0 || rows * columns < best) {
      best = rows * columns;
      s.page_w_mm = w;
      s.page_h_mm = h;
      s.rows = rows;
      s.columns = columns;
    }
  }
  draw_cells(layout, s.plate_mm / 2, s.plate_mm / 2, s);
  // Even tiles: each page prints its share of the plate and the overlap past it.
  const double cell_w = s.plate_mm / s.columns, cell_h = s.plate_mm / s.rows;
  const std::string sizes = marker_sizes(layout);
  for (int r = 0; r < s.rows; ++r) {
    for (int c = 0; c < s.columns; ++c) {
      SheetPage p;
      p.window_x_mm = c * cell_w;
      p.window_y_mm = r * cell_h;
      p.window_w_mm = cell_w + (c + 1 < s.columns ? kOverlapMm : 0);
      p.window_h_mm = cell_h + (r + 1 < s.rows ? kOverlapMm : 0);
      p.at_x_mm = kTileMarginMm;
      p.at_y_mm = kTileMarginMm;
      // Cut along the left and top edges where a neighbour lies under them; lay the cut edge
      // on the neighbour's marks, where this page's window starts on it.
      if (c > 0) ticks(p, true, p.at_x_mm);
      if (r > 0) ticks(p, false, p.at_y_mm);
      if (c + 1 < s.columns) ticks(p, true, p.at_x_mm + cell_w);
      if (r + 1 < s.rows) ticks(p, false, p.at_y_mm + cell_h);
      const double text_y = p.at_y_mm + p.window_h_mm + kTickMm + 6;
      char b[160];
      std::snprintf(
          b, sizeof b, "Page %d of %d: row %d, column %d of %d x %d (%s), printed at 100%%.",
          r * s.columns + c + 1, s.rows * s.columns, r + 1, c + 1, s.rows, s.columns, paper.name);
      p.labels.push_back({p.at_x_mm, text_y, 3.5, b});
      p.labels.push_back({p.at_x_mm, text_y + 5, 3,
                          "Cut at the marks on the left and top edges; lay each cut edge on its "
                          "neighbour's marks, squares over squares."});
      p.labels.push_back({p.at_x_mm, text_y + 9.5, 3, sizes});
      p.scale_bar_x_mm = p.at_x_mm;
      p.scale_bar_y_mm = text_y + 12;
      p.labels.push_back({p.at_x_mm + 105, text_y + 15, 3, "100 mm"});
      s.pages.push_back(std::move(p));
    }
  }
  return s;
}

}  // namespace

std::string paper_names() {
  std::string names = "fit";
  for (const auto& p : kPapers) names += std::string(", ") + p.name;
  return names;
}

MarkerSheet make_marker_sheet(const common::MarkerLayout& layout, const std::string& paper) {
  const double plate_mm = 2000 * layout.plate_half_width_m();
  const double need_w = plate_mm + 2 * kPlateMarginMm,
               need_h = plate_mm + kPlateMarginMm + kTextBandMm;
  const auto holds = [&](double w, double h) { return w >= need_w && h >= need_h; };
  if (paper == "fit") {
    for (size_t i = 0; i < kIsoPapers; ++i) {
      if (holds(kPapers[i].w_mm, kPapers[i].h_mm))
        return whole_page(layout, kPapers[i].name, kPapers[i].w_mm, kPapers[i].h_mm);
    }
    return whole_page(layout, "custom", need_w, need_h);
  }
  for (const auto& p : kPapers) {
    if (paper != p.name) continue;
    if (holds(p.w_mm, p.h_mm)) return whole_page(layout, p.name, p.w_mm, p.h_mm);
    if (holds(p.h_mm, p.w_mm)) return whole_page(layout, p.name, p.h_mm, p.w_mm);
    return tiles(layout, p);
  }
  throw std::invalid_argument("unknown paper '" + paper + "': expected one of " + paper_names());
}

namespace {

std::string extension(const std::string& path) {
  const auto dot = path.rfind('.');
  std::string e = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (auto& ch : e) ch = static_cast<char>(std::tolower(ch));
  return e;
}

std::string xml_escape(const std::string& t) {
  std::string o;
  for (char c : t) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

void write_svg(const MarkerSheet& s, const SheetPage& p, std::ostream& out) {
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << s.page_w_mm << "mm\" height=\""
      << s.page_h_mm << "mm\" viewBox=\"0 0 " << s.page_w_mm << " " << s.page_h_mm << "\">\n"
      << "<rect x=\"0\" y=\"0\" width=\"" << s.page_w_mm << "\" height=\"" << s.page_h_mm
      << "\" fill=\"white\"/>\n"
      << "<clipPath id=\"window\"><rect x=\"" << p.at_x_mm << "\" y=\"" << p.at_y_mm
      << "\" width=\"" << p.window_w_mm << "\" height=\"" << p.window_h_mm << "\"/></clipPath>\n"
      << "<g clip-path=\"url(#window)\"><g transform=\"translate(" << p.at_x_mm - p.window_x_mm
      << " " << p.at_y_mm - p.window_y_mm << ")\">\n"
      << "<rect x=\"" << s.plate_x_mm << "\" y=\"" << s.plate_y_mm << "\" width=\"" << s.plate_mm
      << "\" height=\"" << s.plate_mm
      << "\" fill=\"none\" stroke=\"#bbbbbb\" stroke-width=\"0.2\"/>\n";
  for (const auto& q : s.black) {
    // Each cell is drawn slightly larger so neighbouring cells print without hairline gaps.
    out << "<rect x=\"" << q.x_mm << "\" y=\"" << q.y_mm << "\" width=\"" << q.size_mm + 0.01 << "\" height=\""
        << q.size_mm + 0.01 << "\" fill=\"black\"";
    if (q.rotation_deg != 0) out << " transform=\"rotate(" << q.rotation_deg << " " << q.cx_mm << " " << q.cy_mm << ")\"";
    out << "/>\n";
  }
  out << "</g></g>\n";
  for (const auto& m : p.marks) {
    out << "<line x1=\"" << m.x0_mm << "\" y1=\"" << m.y0_mm << "\" x2=\"" << m.x1_mm << "\" y2=\""
        << m.y1_mm << "\" stroke=\"black\" stroke-width=\"0.25\"/>\n";
  }
  out << "<rect x=\"" << p.scale_bar_x_mm << "\" y=\"" << p.scale_bar_y_mm
      << "\" width=\"100\" height=\"3\" fill=\"black\"/>\n";
  for (const auto& t : p.labels) {
    out << "<text x=\"" << t.x_mm << "\" y=\"" << t.y_mm << "\" font-family=\"sans-serif\" font-size=\"" << t.size_mm
        << "\">" << xml_escape(t.text) << "</text>\n";
  }
  out << "</svg>\n";
}

std::string pdf_escape(const std::string& t) {
  std::string o;
  for (char c : t) {
    if (c == '(' || c == ')' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

// One page's content stream, in points (1 mm = 72 / 25.4 pt), y up from the bottom.
std::string pdf_page(const MarkerSheet& s, const SheetPage& p) {
  const double k = 72.0 / 25.4;
  const double dx = p.at_x_mm - p.window_x_mm, dy = p.at_y_mm - p.window_y_mm;
  const auto X = [&](double x_mm) { return x_mm * k; };
  const auto Y = [&](double y_mm) { return (s.page_h_mm - y_mm) * k; };
  std::ostringstream c;
  c.setf(std::ios::fixed);
  c.precision(3);
  // The window clips the canvas, shifted onto the page.
  c << "q " << X(p.at_x_mm) << " " << Y(p.at_y_mm + p.window_h_mm) << " " << p.window_w_mm * k
    << " " << p.window_h_mm * k << " re W n\n0 g\n";
  for (const auto& q : s.black) {
    c << "q ";
    if (q.rotation_deg != 0) {
      const double a = -q.rotation_deg * M_PI / 180;  // page y flips, so the sense flips too
      const double px = X(q.cx_mm + dx), py = Y(q.cy_mm + dy);
      c << std::cos(a) << " " << std::sin(a) << " " << -std::sin(a) << " " << std::cos(a) << " "
        << px - std::cos(a) * px + std::sin(a) * py << " " << py - std::sin(a) * px - std::cos(a) * py << " cm ";
    }
    c << X(q.x_mm + dx) << " " << Y(q.y_mm + dy + q.size_mm) << " " << (q.size_mm + 0.01) * k << " "
      << (q.size_mm + 0.01) * k << " re f Q\n";
  }
  c << "0.73 G 0.5 w " << X(s.plate_x_mm + dx) << " " << Y(s.plate_y_mm + dy + s.plate_mm) << " "
    << s.plate_mm * k << " " << s.plate_mm * k << " re S\nQ\n";
  c << "0 G 0.7 w\n";
  for (const auto& m : p.marks)
    c << X(m.x0_mm) << " " << Y(m.y0_mm) << " m " << X(m.x1_mm) << " " << Y(m.y1_mm) << " l S\n";
  c << X(p.scale_bar_x_mm) << " " << Y(p.scale_bar_y_mm + 3) << " " << 100 * k << " " << 3 * k
    << " re f\n";
  for (const auto& t : p.labels) {
    c << "BT /F1 " << t.size_mm * k << " Tf " << X(t.x_mm) << " " << Y(t.y_mm) << " Td ("
      << pdf_escape(t.text) << ") Tj ET\n";
  }
  return c.str();
}

void write_pdf(const MarkerSheet& s, std::ostream& out) {
  const double k = 72.0 / 25.4;
  // Objects 1-3: catalog, page tree, font; then each page and its content stream.
  std::string kids;
  for (size_t i = 0; i < s.pages.size(); ++i)
    kids += (i ? " " : "") + std::to_string(4 + 2 * i) + " 0 R";
  std::vector<std::string> objects = {
      "<< /Type /Catalog /Pages 2 0 R >>",
      "<< /Type /Pages /Kids [" + kids + "] /Count " + std::to_string(s.pages.size()) + " >>",
      "<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>"};
  for (size_t i = 0; i < s.pages.size(); ++i) {
    const std::string content = pdf_page(s, s.pages[i]);
    objects.push_back("<< /Type /Page /Parent 2 0 R /MediaBox [0 0 " +
                      std::to_string(s.page_w_mm * k) + " " + std::to_string(s.page_h_mm * k) +
                      "] /Contents " + std::to_string(5 + 2 * i) +
                      " 0 R /Resources << /Font << /F1 3 0 R >> >> >>");
    objects.push_back("<< /Length " + std::to_string(content.size()) + " >>\nstream\n" + content +
                      "endstream");
  }
  std::ostringstream pdf;
  pdf << "%PDF-1.4\n";
  std::vector<size_t> offsets;
  for (size_t i = 0; i < objects.size(); ++i) {
    offsets.push_back(static_cast<size_t>(pdf.tellp()));
    pdf << i + 1 << " 0 obj\n" << objects[i] << "\nendobj\n";
  }
  const auto xref = static_cast<size_t>(pdf.tellp());
  pdf << "xref\n0 " << objects.size() + 1 << "\n0000000000 65535 f \n";
  for (size_t off : offsets) {
    char line[24];
    std::snprintf(line, sizeof line, "%010zu 00000 n \n", off);
    pdf << line;
  }
  pdf << "trailer\n<< /Size " << objects.size() + 1 << " /Root 1 0 R >>\nstartxref\n" << xref << "\n%%EOF\n";
  out << pdf.str();
}

// OpenCV's PNG writer gives no resolution, so a printer or a viewer would take the page at
// 72 or 96 dpi, not at true scale: a pHYs chunk (pixels per metre, PNG specification 11.3.5.3)
// goes after the IHDR chunk, which is first, after the 8-byte signature.
void with_resolution(std::vector<uchar>& png, int dpi) {
  constexpr size_t kAfterIhdr = 8 + 4 + 4 + 13 + 4;
  if (png.size() < kAfterIhdr || std::string(png.begin() + 12, png.begin() + 16) != "IHDR") {
    throw std::runtime_error("OpenCV wrote a PNG without its IHDR first");
  }
  const auto be32 = [](std::vector<uchar>& out, uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<uchar>(v >> shift));
  };
  const auto per_metre = static_cast<uint32_t>(std::lround(dpi / 0.0254));
  std::vector<uchar> chunk;
  be32(chunk, 9);
  for (const char c : std::string("pHYs")) chunk.push_back(static_cast<uchar>(c));
  be32(chunk, per_metre);
  be32(chunk, per_metre);
  chunk.push_back(1);  // the unit is the metre
  be32(chunk,
       static_cast<uint32_t>(::crc32(0, chunk.data() + 4, static_cast<uInt>(chunk.size() - 4))));
  png.insert(png.begin() + kAfterIhdr, chunk.begin(), chunk.end());
}

void write_png(const MarkerSheet& s, const SheetPage& p, const std::string& path, int dpi) {
  const double px_per_mm = dpi / 25.4;
  const auto px = [&](double mm) { return static_cast<int>(std::lround(mm * px_per_mm)); };
  cv::Mat page(px(s.page_h_mm), px(s.page_w_mm), CV_8UC1, cv::Scalar(255));
  // The canvas is drawn into the window's pixels, which clip it.
  const cv::Rect window =
      cv::Rect(px(p.at_x_mm), px(p.at_y_mm), px(p.window_w_mm), px(p.window_h_mm)) &
      cv::Rect(0, 0, page.cols, page.rows);
  cv::Mat in_window = page(window);
  auto W = [&](double x, double y) {
    return cv::Point2f(static_cast<float>((x - p.window_x_mm) * px_per_mm),
                       static_cast<float>((y - p.window_y_mm) * px_per_mm));
  };
  cv::rectangle(in_window, W(s.plate_x_mm, s.plate_y_mm),
                W(s.plate_x_mm + s.plate_mm, s.plate_y_mm + s.plate_mm), cv::Scalar(190), 1);
  for (const auto& q : s.black) {
    const double a = q.rotation_deg * M_PI / 180;
    std::vector<cv::Point> poly;
    for (const auto& [dx, dy] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}}) {
      const double x = q.x_mm + dx * q.size_mm - q.cx_mm, y = q.y_mm + dy * q.size_mm - q.cy_mm;
      const cv::Point2f c = W(q.cx_mm + std::cos(a) * x - std::sin(a) * y,
                              q.cy_mm + std::sin(a) * x + std::cos(a) * y);
      poly.emplace_back(static_cast<int>(std::lround(c.x)), static_cast<int>(std::lround(c.y)));
    }
    cv::fillConvexPoly(in_window, poly, cv::Scalar(0));
  }
  auto P = [&](double x, double y) { return cv::Point(px(x), px(y)); };
  for (const auto& m : p.marks)
    cv::line(page, P(m.x0_mm, m.y0_mm), P(m.x1_mm, m.y1_mm), cv::Scalar(0), std::max(1, px(0.25)));
  cv::rectangle(page, P(p.scale_bar_x_mm, p.scale_bar_y_mm),
                P(p.scale_bar_x_mm + 100, p.scale_bar_y_mm + 3), cv::Scalar(0), cv::FILLED);
  for (const auto& t : p.labels) {
    cv::putText(page, t.text, P(t.x_mm, t.y_mm), cv::FONT_HERSHEY_SIMPLEX, t.size_mm * px_per_mm / 22, cv::Scalar(0),
                std::max(1, static_cast<int>(t.size_mm * px_per_mm / 12)), cv::LINE_AA);
  }
  std::vector<uchar> png;
  if (!cv::imencode(".png", page, png, {cv::IMWRITE_PNG_COMPRESSION, 9}))
    throw std::runtime_error("cannot encode " + path);
  with_resolution(png, dpi);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out.flush()) throw std::runtime_error("cannot write " + path);
}

}  // namespace

std::vector<std::string> sheet_files(const MarkerSheet& sheet, const std::string& path) {
  if (sheet.pages.size() == 1 || extension(path) == "pdf") return {path};
  const auto dot = path.rfind('.');
  const auto slash = path.rfind('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  const std::string stem = has_ext ? path.substr(0, dot) : path,
                    ext = has_ext ? path.substr(dot) : "";
  std::vector<std::string> files;
  for (size_t i = 0; i < sheet.pages.size(); ++i)
    files.push_back(stem + "-" + std::to_string(i + 1) + ext);
  return files;
}

void write_marker_sheet(const MarkerSheet& sheet, const std::string& path, int dpi) {
  const std::string ext = extension(path);
  if (ext != "png" && ext != "svg" && ext != "pdf") {
    throw std::runtime_error("unknown sheet format '." + ext + "': use .svg, .pdf or .png");
  }
  const auto files = sheet_files(sheet, path);
  if (ext == "pdf") {
    std::ofstream out(path, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + path);
    write_pdf(sheet, out);
    if (!out.flush()) throw std::runtime_error("error while writing " + path);
    return;
  }
  for (size_t i = 0; i < files.size(); ++i) {
    if (ext == "png") {
      write_png(sheet, sheet.pages[i], files[i], dpi);
      continue;
    }
    std::ofstream out(files[i], std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + files[i]);
    write_svg(sheet, sheet.pages[i], out);
    if (!out.flush()) throw std::runtime_error("error while writing " + files[i]);
  }
}

}  // namespace alight::ground_station::vision
