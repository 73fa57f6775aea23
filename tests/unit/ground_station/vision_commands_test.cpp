#include "ground_station/vision_commands.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "../python_reads.hpp"
#include "common/params.hpp"
#include "ground_station/vision/marker_sheet.hpp"
#include "vision_scenes.hpp"

namespace alight::ground_station {
namespace {

using ::testing::HasSubstr;

const std::string kOut = ALIGHT_TEST_OUTPUT_DIR;

TEST(MarkerSheet, PngPrintsTheLayoutAtTrueScale) {
  const auto layout = common::default_earuco_layout();
  const auto sheet = vision::make_marker_sheet(layout);
  EXPECT_EQ(sheet.page_name, "A2");  // a 380 mm plate does not fit A3's 297 mm width
  const int dpi = 150;
  vision::write_marker_sheet(sheet, kOut + "/sheet.png", dpi);
  const cv::Mat page = cv::imread(kOut + "/sheet.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(page.empty());
  EXPECT_NEAR(page.cols, 420.0 / 25.4 * dpi, 1);
  EXPECT_EQ(vision::sheet_files(sheet, kOut + "/sheet.png"),
            std::vector<std::string>{kOut + "/sheet.png"});
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(page, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_1000), corners, ids);
  std::map<int, double> side_px;
  for (size_t i = 0; i < ids.size(); ++i) side_px[ids[i]] = cv::norm(corners[i][0] - corners[i][1]);
  ASSERT_TRUE(side_px.contains(190));
  ASSERT_TRUE(side_px.contains(979));
  EXPECT_NEAR(side_px[190], 285 / 25.4 * dpi, 3);
  EXPECT_NEAR(side_px[979], 50 / 25.4 * dpi, 3);
  // The page says its own resolution, as Pillow (a reader independent of OpenCV and of us,
  // checking the chunk's CRC) reads it: a printer then prints it at true scale.
  EXPECT_EQ(testing::python_reads("import sys\n"
                                  "from PIL import Image\n"
                                  "im = Image.open(sys.argv[1]); im.load()\n"
                                  "print('%.1f %.1f %s' % (im.info['dpi'] + (im.size[0],)))\n",
                                  kOut + "/sheet.png"),
            "150.0 150.0 " + std::to_string(page.cols) + "\n");
}

TEST(MarkerSheet, SvgAndPdfAreWellFormed) {
  const auto sheet = vision::make_marker_sheet(common::default_earuco_layout());
  vision::write_marker_sheet(sheet, kOut + "/sheet.svg");
  vision::write_marker_sheet(sheet, kOut + "/sheet.pdf");
  std::stringstream svg, pdf;
  svg << std::ifstream(kOut + "/sheet.svg").rdbuf();
  pdf << std::ifstream(kOut + "/sheet.pdf", std::ios::binary).rdbuf();
  EXPECT_THAT(svg.str(), HasSubstr("width=\"420mm\""));
  EXPECT_THAT(svg.str(), HasSubstr("100 mm"));
  const std::string p = pdf.str();
  ASSERT_EQ(p.rfind("%PDF-1.4", 0), 0u);
  // startxref points at the cross-reference table, whose entries point at their objects.
  const auto sx = p.rfind("startxref\n");
  const size_t xref = std::stoul(p.substr(sx + 10));
  EXPECT_EQ(p.compare(xref, 4, "xref"), 0);
  const size_t first = std::stoul(p.substr(xref + 5 + 4 + 20, 10));  // "xref\n0 6\n" + free entry
  EXPECT_EQ(p.compare(first, 7, "1 0 obj"), 0);
  EXPECT_THROW(vision::write_marker_sheet(sheet, kOut + "/sheet.doc"), std::runtime_error);
  EXPECT_THROW(vision::write_marker_sheet(sheet, "/no/such/dir/sheet.svg"), std::runtime_error);
}

// What one reader (ours, poppler, librsvg) rasterises a sheet's pages to, at `dpi`.
using Rasterise =
    std::function<std::vector<cv::Mat>(const vision::MarkerSheet&, const std::string& name)>;

int to_px(double mm, int dpi) { return static_cast<int>(std::lround(mm * dpi / 25.4)); }

// A tiled sheet's pages, as a reader draws them, against the same reader's drawing of the
// plate whole on one page: each page's window must be that part of the plate, to within the
// readers' own rounding of an edge to a pixel (here a right tile differs on under 40 % of its
// edge pixels, and one half a millimetre off on 100-140 %); and the pages, put together by their
// windows, carry both markers at true scale, square.
void expect_tiles_make_the_plate(const Rasterise& rasterise, const std::string& reader, int dpi) {
  const auto layout = common::default_earuco_layout();
  const auto whole = vision::make_marker_sheet(layout);
  const auto tiled = vision::make_marker_sheet(layout, "A4");
  const cv::Mat whole_page = rasterise(whole, "whole").at(0);
  const auto pages = rasterise(tiled, "tiles");
  ASSERT_EQ(pages.size(), tiled.pages.size()) << reader;
  const cv::Rect plate_on_page(to_px(whole.plate_x_mm, dpi), to_px(whole.plate_y_mm, dpi),
                               to_px(whole.plate_mm, dpi), to_px(whole.plate_mm, dpi));
  cv::Mat reference = whole_page(plate_on_page) < 128;
  cv::Mat plate(reference.size(), CV_8UC1, cv::Scalar(255));
  for (size_t i = 0; i < pages.size(); ++i) {
    const auto& p = tiled.pages[i];
    EXPECT_NEAR(pages[i].cols, tiled.page_w_mm / 25.4 * dpi, 1) << reader << " page " << i + 1;
    const cv::Rect on_plate = cv::Rect(to_px(p.window_x_mm, dpi), to_px(p.window_y_mm, dpi),
                                       to_px(p.window_w_mm, dpi), to_px(p.window_h_mm, dpi)) &
                              cv::Rect(0, 0, plate.cols, plate.rows);
    // A pixel in from the window's edge, where each reader rounds the clip its own way.
    const cv::Rect inner(on_plate.x + 1, on_plate.y + 1, on_plate.width - 2, on_plate.height - 2);
    const cv::Mat window = pages[i](
        cv::Rect(to_px(p.at_x_mm, dpi) + 1, to_px(p.at_y_mm, dpi) + 1, inner.width, inner.height));
    const cv::Mat ref = reference(inner);
    cv::Mat edges_x, edges_y;
    cv::bitwise_xor(ref(cv::Rect(1, 0, ref.cols - 1, ref.rows)),
                    ref(cv::Rect(0, 0, ref.cols - 1, ref.rows)), edges_x);
    cv::bitwise_xor(ref(cv::Rect(0, 1, ref.cols, ref.rows - 1)),
                    ref(cv::Rect(0, 0, ref.cols, ref.rows - 1)), edges_y);
    const int edge_px = cv::countNonZero(edges_x) + cv::countNonZero(edges_y);
    cv::Mat differ;
    cv::bitwise_xor(window < 128, ref, differ);
    EXPECT_LE(cv::countNonZero(differ), 20 + edge_px * 3 / 5)
        << reader << " page " << i + 1 << ": " << edge_px << " edge pixels";
    window.copyTo(plate(inner));
  }
  cv::Mat framed;
  cv::copyMakeBorder(plate, framed, 40, 40, 40, 40, cv::BORDER_CONSTANT, cv::Scalar(255));
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(framed, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_1000),
                           corners, ids);
  std::map<int, std::vector<cv::Point2f>> found;
  for (size_t i = 0; i < ids.size(); ++i) found[ids[i]] = corners[i];
  ASSERT_TRUE(found.contains(190)) << reader;
  ASSERT_TRUE(found.contains(979)) << reader;
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(cv::norm(found[190][k] - found[190][(k + 1) % 4]), 285 / 25.4 * dpi, 3)
        << reader << " side " << k;
  }
  EXPECT_NEAR(cv::norm(found[979][0] - found[979][1]), 50 / 25.4 * dpi, 3) << reader;
}

std::vector<cv::Mat> read_pngs(const std::vector<std::string>& files) {
  std::vector<cv::Mat> pages;
  for (const auto& f : files) pages.push_back(cv::imread(f, cv::IMREAD_GRAYSCALE));
  return pages;
}

// A lab without a large printer prints the 380 mm plate on A4: six pages at true scale that,
// cut and laid together, are the plate. Checked on our PNGs, and on our PDF and SVGs as two
// independent renderers draw them (poppler's pdftoppm, librsvg's rsvg-convert).
TEST(MarkerSheet, TilesOnA4PutBackTogetherIntoThePlate) {
  const auto sheet = vision::make_marker_sheet(common::default_earuco_layout(), "A4");
  ASSERT_EQ(sheet.pages.size(), 6u);
  EXPECT_EQ(sheet.rows * sheet.columns, 6);
  EXPECT_DOUBLE_EQ(std::min(sheet.page_w_mm, sheet.page_h_mm), 210);
  EXPECT_DOUBLE_EQ(std::max(sheet.page_w_mm, sheet.page_h_mm), 297);
  const auto pngs = vision::sheet_files(sheet, kOut + "/tiles.png");
  ASSERT_EQ(pngs.size(), 6u);
  EXPECT_EQ(pngs[5], kOut + "/tiles-6.png");
  EXPECT_EQ(vision::sheet_files(sheet, kOut + "/tiles.pdf"),
            std::vector<std::string>{kOut + "/tiles.pdf"});
  const int dpi = 100;
  expect_tiles_make_the_plate(
      [&](const vision::MarkerSheet& s, const std::string& name) {
        const std::string path = kOut + "/" + name + ".png";
        vision::write_marker_sheet(s, path, dpi);
        return read_pngs(vision::sheet_files(s, path));
      },
      "png", dpi);
  expect_tiles_make_the_plate(
      [&](const vision::MarkerSheet& s, const std::string& name) {
        const std::string path = kOut + "/" + name + ".pdf";
        vision::write_marker_sheet(s, path);
        const std::string out = testing::output_of(
            "/usr/bin/pdftoppm -r " + std::to_string(dpi) + " -gray -png '" + path + "'",
            kOut + "/poppler-" + name);
        EXPECT_EQ(out.rfind("exit", 0), std::string::npos) << out;
        std::vector<std::string> files;
        for (size_t i = 1; i <= s.pages.size(); ++i) {
          files.push_back(kOut + "/poppler-" + name +
                          (s.pages.size() == 1 ? "-1" : "-" + std::to_string(i)) + ".png");
        }
        return read_pngs(files);
      },
      "pdf through poppler", dpi);
  expect_tiles_make_the_plate(
      [&](const vision::MarkerSheet& s, const std::string& name) {
        const std::string path = kOut + "/" + name + ".svg";
        vision::write_marker_sheet(s, path);
        std::vector<std::string> files;
        for (const auto& svg : vision::sheet_files(s, path)) {
          const std::string out = testing::output_of(
              "/usr/bin/rsvg-convert --dpi-x " + std::to_string(dpi) + " --dpi-y " +
                  std::to_string(dpi) + " --background-color white -o '" + svg + ".png'",
              svg);
          EXPECT_EQ(out.rfind("exit", 0), std::string::npos) << out;
          files.push_back(svg + ".png");
        }
        return read_pngs(files);
      },
      "svg through librsvg", dpi);
}

// A paper the plate fits on prints it whole on that paper (turned where it fits only so);
// an unknown paper is refused with the names it takes.
TEST(MarkerSheet, APaperThatHoldsThePlatePrintsItWhole) {
  const auto layout = common::default_earuco_layout();
  const auto a1 = vision::make_marker_sheet(layout, "A1");
  ASSERT_EQ(a1.pages.size(), 1u);
  EXPECT_EQ(a1.page_name, "A1");
  EXPECT_DOUBLE_EQ(a1.page_w_mm, 594);
  EXPECT_EQ(vision::make_marker_sheet(layout, "fit").page_name, "A2");
  try {
    vision::make_marker_sheet(layout, "B5");
    ADD_FAILURE() << "B5 was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("'B5'"));
    EXPECT_THAT(e.what(), HasSubstr("letter"));
  }
}

// The command writes every tile, and names the option it refuses.
TEST(MarkerCommand, WritesEveryTileAndRefusesAnUnknownPaper) {
  MarkerCommandOptions o;
  o.layout_file = std::string(ALIGHT_CONFIG_DIR) + "/marker_earuco.yaml";
  o.out = kOut + "/command-tiles.png";
  o.dpi = 72;
  o.paper = "letter";
  for (int i = 1; i <= 6; ++i)
    std::filesystem::remove(kOut + "/command-tiles-" + std::to_string(i) + ".png");
  EXPECT_EQ(run_marker_command(o), 0);
  for (int i = 1; i <= 6; ++i) {
    EXPECT_FALSE(cv::imread(kOut + "/command-tiles-" + std::to_string(i) + ".png").empty()) << i;
  }
  o.paper = "a4";
  try {
    run_marker_command(o);
    ADD_FAILURE() << "a4 was taken";
  } catch (const common::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--paper"));
    EXPECT_THAT(e.what(), HasSubstr("A4"));
  }
}

TEST(DetectCommand, OneJsonLinePerImageWithErrorsPerImage) {
  const common::CameraModel cam;
  const auto layout = common::default_earuco_layout();
  const sim::MarkerRenderer r(cam, layout);
  std::mt19937 rng(1);
  cv::imwrite(kOut + "/detect_1m.png", r.render(sim::camera_above_target(1.0, 0.02, 0.01, 0.3), vision::testing::realistic(), rng));
  cv::imwrite(kOut + "/detect_0.5m.png", r.render(sim::camera_above_target(0.5, 0.0, 0.0, 0.3), vision::testing::realistic(), rng));
  cv::imwrite(kOut + "/detect_wrong_size.png", cv::Mat(100, 100, CV_8UC1, cv::Scalar(128)));
  std::ofstream(kOut + "/detect_garbage.png") << "not an image";
  DetectCommandOptions o;
  o.camera_file = std::string(ALIGHT_CONFIG_DIR) + "/camera_ardrone2_bottom.yaml";
  o.layout_file = std::string(ALIGHT_CONFIG_DIR) + "/marker_earuco.yaml";
  o.images = {kOut + "/detect_1m.png", kOut + "/detect_garbage.png", kOut + "/detect_0.5m.png", kOut + "/detect_wrong_size.png"};
  ::testing::internal::CaptureStdout();
  const int rc = run_detect_command(o);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, 1);  // two images could not be used
  std::vector<std::string> lines;
  std::stringstream ss(out);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_THAT(lines[0], HasSubstr("\"ok\":true"));
  EXPECT_THAT(lines[0], HasSubstr("\"id\":190"));
  EXPECT_THAT(lines[0], HasSubstr("\"selected\":979"));  // 1.0 m is below the 1.15 m switch
  EXPECT_THAT(lines[1], HasSubstr("\"ok\":false,\"error\":\"cannot read the image\""));
  EXPECT_THAT(lines[2], HasSubstr("\"selected\":979"));
  EXPECT_THAT(lines[3], HasSubstr("image is 100x100, the calibration is for 320x240"));
}

// detect's lines read back by Python's json module, one per image, for paths with quotes, a
// comma, a backslash, a line break, a control character and a byte that is not UTF-8 (a
// Latin-1 name) in them: each path comes back byte for byte, the last with U+FFFD for that
// byte. Before, that byte went out raw, and the line was not UTF-8, which JSON must be (the
// others it escaped already).
TEST(DetectCommand, HostilePathsReadBackInPythonsJsonModule) {
  const common::CameraModel cam;
  const auto layout = common::default_earuco_layout();
  const sim::MarkerRenderer r(cam, layout);
  std::mt19937 rng(2);
  const std::vector<std::string> names = {"say \"hi\", twice.png", "back\\slash.png",
                                          "two\nlines.png", "bell\x07.png", "caf\xe9.png"};
  DetectCommandOptions o;
  o.camera_file = std::string(ALIGHT_CONFIG_DIR) + "/camera_ardrone2_bottom.yaml";
  o.layout_file = std::string(ALIGHT_CONFIG_DIR) + "/marker_earuco.yaml";
  const cv::Mat img =
      r.render(sim::camera_above_target(1.0, 0.0, 0.0, 0.3), vision::testing::realistic(), rng);
  for (const auto& n : names) {
    ASSERT_TRUE(cv::imwrite(kOut + "/" + n, img)) << n;
    o.images.push_back(kOut + "/" + n);
  }
  o.images.push_back(kOut + "/missing \"file\".png");
  ::testing::internal::CaptureStdout();
  run_detect_command(o);
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string file = kOut + "/detect_hostile.jsonl";
  std::ofstream(file) << out;
  const std::string got = testing::python_reads(
      "import json, sys\n"
      "def bad(c): raise ValueError(c)\n"
      "for l in open(sys.argv[1], encoding='utf-8'):\n"
      "  d = json.loads(l, parse_constant=bad)\n"
      "  print(d['image'].encode().hex(), d['ok'])\n",
      file);
  std::string want;
  for (size_t i = 0; i < o.images.size(); ++i) {
    std::string shown = o.images[i];
    if (const auto at = shown.find('\xe9'); at != std::string::npos)
      shown.replace(at, 1, "\xef\xbf\xbd");
    want += testing::hex(shown) + (i < names.size() ? " True\n" : " False\n");
  }
  EXPECT_EQ(got, want) << out;
}

}  // namespace
}  // namespace alight::ground_station

namespace alight::ground_station {
namespace {

// A camera on a sphere of radius dist over the board's centre (azimuth az, elevation el off the
// board's normal), looking at it and turned by twist about the line of sight: T_cam_target.
Eigen::Isometry3d looking_at_board(double az, double el, double dist, double twist) {
  const Eigen::Vector3d p(dist * std::sin(el) * std::cos(az), dist * std::sin(el) * std::sin(az), dist * std::cos(el));
  const Eigen::Vector3d z = -p.normalized();
  const Eigen::Vector3d x = Eigen::AngleAxisd(twist, z) * z.cross(Eigen::Vector3d::UnitY()).normalized();
  Eigen::Isometry3d T_target_cam = Eigen::Isometry3d::Identity();
  T_target_cam.linear() << x, z.cross(x), z;
  T_target_cam.translation() = p;
  return T_target_cam.inverse();
}

TEST(Calibrate, RecoversAKnownCameraFromRenderedChessboards) {
  // A 9x7-square chessboard of 25 mm squares, on a white margin of one square, seen by a
  // camera with known intrinsics and barrel distortion from varied angles.
  const int sq = 60;
  cv::Mat tex(11 * sq, 11 * sq, CV_8UC1, cv::Scalar(235));
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 9; ++c) {
      if ((r + c) % 2 == 0) tex(cv::Rect((c + 1) * sq, (r + 2) * sq, sq, sq)).setTo(20);
    }
  }
  common::CameraModel truth;
  truth.fx = 330;
  truth.fy = 328;
  truth.cx = 162;
  truth.cy = 118;
  truth.dist = {-0.18, 0.04, 0, 0, 0};
  const sim::MarkerRenderer r(truth, tex, 11 * 0.025);
  std::mt19937 rng(3);
  std::vector<std::string> files;
  for (int k = 0; k < 14; ++k) {
    // Views from around a sphere over the board's centre, each looking at it, up to 35
    // degrees off its normal, turned about the line of sight.
    const Eigen::Isometry3d T =
        looking_at_board(2 * M_PI * k / 14, (k % 2 ? 35.0 : 20.0) * M_PI / 180, 0.38 + 0.03 * (k % 3), 0.3 * k);
    sim::RenderOptions o;
    o.noise_sigma = 2;
    o.blur_sigma_px = 0.5;
    files.push_back(kOut + "/board_" + std::to_string(k) + ".png");
    cv::imwrite(files.back(), r.render(T, o, rng));
  }
  files.push_back(kOut + "/detect_garbage.png");  // an unreadable one among them is skipped
  std::ofstream(files.back()) << "not an image";
  CalibrateCommandOptions o;
  o.out = kOut + "/calibrated.yaml";
  o.images = files;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(run_calibrate_command(o), 0);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(out, HasSubstr("RMS reprojection error"));
  const auto got = common::load_camera_model(o.out);
  std::printf("%s", out.c_str());
  EXPECT_NEAR(got.fx, truth.fx, 0.015 * truth.fx);
  EXPECT_NEAR(got.fy, truth.fy, 0.015 * truth.fy);
  EXPECT_NEAR(got.cx, truth.cx, 4);
  EXPECT_NEAR(got.cy, truth.cy, 4);
  EXPECT_NEAR(got.dist[0], truth.dist[0], 0.04);
  // Too few views is an error that says so.
  o.images = {files[0], files[1]};
  EXPECT_THROW(run_calibrate_command(o), std::runtime_error);
}

}  // namespace
}  // namespace alight::ground_station

#include <opencv2/aruco/charuco.hpp>

namespace alight::ground_station {
namespace {

TEST(Calibrate, CharucoBoardToo) {
  // A 7x5 ChArUco board of 30 mm squares and 22 mm markers, drawn by OpenCV, on a white margin.
  const auto board = cv::aruco::CharucoBoard::create(7, 5, 0.03f, 0.022f,
                                                     cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_1000));
  cv::Mat drawn;
  board->draw(cv::Size(700, 500), drawn, 0, 1);
  cv::Mat tex(900, 900, CV_8UC1, cv::Scalar(255));
  drawn.copyTo(tex(cv::Rect(100, 200, 700, 500)));
  common::CameraModel truth;
  truth.fx = 325;
  truth.fy = 325;
  truth.cx = 161;
  truth.cy = 121;
  truth.dist = {-0.1, 0.0, 0, 0, 0};
  const sim::MarkerRenderer r(truth, tex, 0.27);  // 900 px for 0.27 m: 100 px a square
  std::mt19937 rng(5);
  std::vector<std::string> files;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Isometry3d T = looking_at_board(2 * M_PI * k / 12, (k % 2 ? 30.0 : 15.0) * M_PI / 180, 0.36, 0.2 * k);
    sim::RenderOptions o;
    o.noise_sigma = 1.5;
    files.push_back(kOut + "/charuco_" + std::to_string(k) + ".png");
    cv::imwrite(files.back(), r.render(T, o, rng));
  }
  CalibrateCommandOptions o;
  o.board = "charuco";
  o.squares_x = 7;
  o.squares_y = 5;
  o.square_m = 0.03;
  o.marker_m = 0.022;
  o.out = kOut + "/calibrated_charuco.yaml";
  o.images = files;
  ::testing::internal::CaptureStdout();
  const int rc = run_calibrate_command(o);
  const std::string out = ::testing::internal::GetCapturedStdout();
  std::printf("%s", out.c_str());
  ASSERT_EQ(rc, 0);
  const auto got = common::load_camera_model(o.out);
  EXPECT_NEAR(got.fx, truth.fx, 0.02 * truth.fx);
  EXPECT_NEAR(got.cx, truth.cx, 5);
  // k1, k2 and k3 trade off against each other when the board covers only the middle of the
  // view; what must agree is the lens model where the board was seen.
  for (double x = 100; x <= 220; x += 20) {
    for (double y = 70; y <= 170; y += 20) {
      const Eigen::Vector2d a = truth.undistort({x, y}), b = got.undistort({x, y});
      EXPECT_LT(truth.fx * (a - b).norm(), 2.0) << x << ", " << y;  // pixels; cx alone is off by 1
    }
  }
}

}  // namespace
}  // namespace alight::ground_station
