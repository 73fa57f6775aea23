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

MarkerSheet make_marker_sheet(const common::MarkerLayout& layout) {
  MarkerSheet s;
  const double plate_mm = 2000 * layout.plate_half_width_m();
  // The smallest ISO A page, portrait, that holds the plate with a 15 mm margin and room for
  // the labels and the scale bar below it.
  const std::pair<const char*, std::pair<double, double>> pages[] = {
      {"A4", {210, 297}}, {"A3", {297, 420}}, {"A2", {420, 594}}, {"A1", {594, 841}}, {"A0", {841, 1189}}};
  const double need_w = plate_mm + 30, need_h = plate_mm + 30 + 40;
  s.page_name = "custom";
  s.width_mm = need_w;
  s.height_mm = need_h;
  for (const auto& [name, size] : pages) {
    if (size.first >= need_w && size.second >= need_h) {
      s.page_name = name;
      s.width_mm = size.first;
      s.height_mm = size.second;
      break;
    }
  }
  s.plate_mm = plate_mm;
  s.plate_x_mm = (s.width_mm - plate_mm) / 2;
  s.plate_y_mm = 15;
  const double ox = s.plate_x_mm + plate_mm / 2, oy = s.plate_y_mm + plate_mm / 2;  // target origin
  const auto dict = cv::aruco::getPredefinedDictionary(layout.dictionary_id());
  const int cells = layout.marker_bits + 2;
  std::string sizes;
  for (size_t i = 0; i < layout.markers.size(); ++i) {
    const auto& m = layout.markers[i];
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
    char b[96];
    std::snprintf(b, sizeof b, "%sid %d: %.1f mm", sizes.empty() ? "" : ", ", m.id, 1000 * m.side_m);
    sizes += b;
  }
  const double text_y = s.plate_y_mm + plate_mm + 10;
  s.labels.push_back({s.plate_x_mm, text_y, 4.5, layout.dictionary + "  " + sizes});
  s.labels.push_back({s.plate_x_mm, text_y + 7, 3.5,
                      "Print at 100% (no fit to page). Check: the bar below must measure 100 mm. "
                      "Keep the white margin: the outer marker is not detected without it."});
  s.scale_bar_x_mm = s.plate_x_mm;
  s.scale_bar_y_mm = text_y + 14;
  s.labels.push_back({s.plate_x_mm + 105, text_y + 18, 3.5, "100 mm"});
  return s;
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

void write_svg(const MarkerSheet& s, std::ostream& out) {
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << s.width_mm << "mm\" height=\"" << s.height_mm
      << "mm\" viewBox=\"0 0 " << s.width_mm << " " << s.height_mm << "\">\n"
      << "<rect x=\"0\" y=\"0\" width=\"" << s.width_mm << "\" height=\"" << s.height_mm << "\" fill=\"white\"/>\n"
      << "<rect x=\"" << s.plate_x_mm << "\" y=\"" << s.plate_y_mm << "\" width=\"" << s.plate_mm << "\" height=\""
      << s.plate_mm << "\" fill=\"none\" stroke=\"#bbbbbb\" stroke-width=\"0.2\"/>\n";
  for (const auto& q : s.black) {
    // Each cell is drawn slightly larger so neighbouring cells print without hairline gaps.
    out << "<rect x=\"" << q.x_mm << "\" y=\"" << q.y_mm << "\" width=\"" << q.size_mm + 0.01 << "\" height=\""
        << q.size_mm + 0.01 << "\" fill=\"black\"";
    if (q.rotation_deg != 0) out << " transform=\"rotate(" << q.rotation_deg << " " << q.cx_mm << " " << q.cy_mm << ")\"";
    out << "/>\n";
  }
  out << "<rect x=\"" << s.scale_bar_x_mm << "\" y=\"" << s.scale_bar_y_mm << "\" width=\"100\" height=\"3\" fill=\"black\"/>\n";
  for (const auto& t : s.labels) {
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

void write_pdf(const MarkerSheet& s, std::ostream& out) {
  // One page, vector content, in points (1 mm = 72 / 25.4 pt), y up from the bottom.
  const double k = 72.0 / 25.4;
  std::ostringstream c;
  c.setf(std::ios::fixed);
  c.precision(3);
  c << "0 g\n";
  for (const auto& q : s.black) {
    c << "q ";
    if (q.rotation_deg != 0) {
      const double a = -q.rotation_deg * M_PI / 180;  // page y flips, so the sense flips too
      const double px = q.cx_mm * k, py = (s.height_mm - q.cy_mm) * k;
      c << std::cos(a) << " " << std::sin(a) << " " << -std::sin(a) << " " << std::cos(a) << " "
        << px - std::cos(a) * px + std::sin(a) * py << " " << py - std::sin(a) * px - std::cos(a) * py << " cm ";
    }
    c << q.x_mm * k << " " << (s.height_mm - q.y_mm - q.size_mm) * k << " " << (q.size_mm + 0.01) * k << " "
      << (q.size_mm + 0.01) * k << " re f Q\n";
  }
  c << "0.73 G 0.5 w " << s.plate_x_mm * k << " " << (s.height_mm - s.plate_y_mm - s.plate_mm) * k << " " << s.plate_mm * k
    << " " << s.plate_mm * k << " re S\n";
  c << s.scale_bar_x_mm * k << " " << (s.height_mm - s.scale_bar_y_mm - 3) * k << " " << 100 * k << " " << 3 * k << " re f\n";
  for (const auto& t : s.labels) {
    c << "BT /F1 " << t.size_mm * k << " Tf " << t.x_mm * k << " " << (s.height_mm - t.y_mm) * k << " Td ("
      << pdf_escape(t.text) << ") Tj ET\n";
  }
  const std::string content = c.str();
  std::vector<std::string> objects = {
      "<< /Type /Catalog /Pages 2 0 R >>",
      "<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
      "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 " + std::to_string(s.width_mm * k) + " " +
          std::to_string(s.height_mm * k) + "] /Contents 4 0 R /Resources << /Font << /F1 5 0 R >> >> >>",
      "<< /Length " + std::to_string(content.size()) + " >>\nstream\n" + content + "endstream",
      "<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>"};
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

void write_png(const MarkerSheet& s, const std::string& path, int dpi) {
  const double px_per_mm = dpi / 25.4;
  cv::Mat page(static_cast<int>(std::lround(s.height_mm * px_per_mm)), static_cast<int>(std::lround(s.width_mm * px_per_mm)),
               CV_8UC1, cv::Scalar(255));
  auto P = [&](double x, double y) { return cv::Point2f(static_cast<float>(x * px_per_mm), static_cast<float>(y * px_per_mm)); };
  cv::rectangle(page, P(s.plate_x_mm, s.plate_y_mm), P(s.plate_x_mm + s.plate_mm, s.plate_y_mm + s.plate_mm), cv::Scalar(190), 1);
  for (const auto& q : s.black) {
    const double a = q.rotation_deg * M_PI / 180;
    std::vector<cv::Point> poly;
    for (const auto& [dx, dy] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}}) {
      const double x = q.x_mm + dx * q.size_mm - q.cx_mm, y = q.y_mm + dy * q.size_mm - q.cy_mm;
      const cv::Point2f p = P(q.cx_mm + std::cos(a) * x - std::sin(a) * y, q.cy_mm + std::sin(a) * x + std::cos(a) * y);
      poly.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    }
    cv::fillConvexPoly(page, poly, cv::Scalar(0));
  }
  cv::rectangle(page, P(s.scale_bar_x_mm, s.scale_bar_y_mm), P(s.scale_bar_x_mm + 100, s.scale_bar_y_mm + 3), cv::Scalar(0), cv::FILLED);
  for (const auto& t : s.labels) {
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

void write_marker_sheet(const MarkerSheet& sheet, const std::string& path, int dpi) {
  const std::string ext = extension(path);
  if (ext == "png") {
    write_png(sheet, path, dpi);
    return;
  }
  if (ext != "svg" && ext != "pdf") throw std::runtime_error("unknown sheet format '." + ext + "': use .svg, .pdf or .png");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path);
  if (ext == "svg") write_svg(sheet, out);
  else write_pdf(sheet, out);
  if (!out) throw std::runtime_error("error while writing " + path);
}

}  // namespace alight::ground_station::vision
