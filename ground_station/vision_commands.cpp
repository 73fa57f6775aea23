#include "ground_station/vision_commands.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "common/params.hpp"
#include "ground_station/vision/calibration.hpp"
#include "ground_station/vision/marker_detector.hpp"
#include "ground_station/vision/marker_pose.hpp"
#include "ground_station/vision/marker_sheet.hpp"

namespace alight::ground_station {

namespace {

using Json = nlohmann::ordered_json;

// A figure to the decimals it deserves (a pixel to a thousandth, a metre to a hundredth of a
// millimetre). One that is not finite stays so, and the library writes it as null.
double rounded(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(v * scale) / scale;
}

Json pose_json(const vision::MarkerPose& p) {
  const Eigen::Quaterniond q(p.T_cam_target.linear());
  const Eigen::Vector3d t = p.T_cam_target.translation();
  return {{"t_cam_target_m", {rounded(t.x(), 5), rounded(t.y(), 5), rounded(t.z(), 5)}},
          {"q_cam_target_wxyz",
           {rounded(q.w(), 6), rounded(q.x(), 6), rounded(q.y(), 6), rounded(q.z(), 6)}},
          {"reprojection_px", rounded(p.reprojection_px, 3)},
          {"ambiguous", p.ambiguous},
          {"fallback", p.fallback}};
}

// One line of output: any byte of a path that is not UTF-8 replaced, not refused.
void print_line(const Json& j) {
  std::printf("%s\n", j.dump(-1, ' ', false, Json::error_handler_t::replace).c_str());
}

}  // namespace

int run_detect_command(const DetectCommandOptions& o) {
  const auto camera = common::load_camera_model(o.camera_file);
  const auto layout = common::load_marker_layout(o.layout_file);
  vision::SelectorParams sp;
  if (o.selection == "hysteresis") sp.policy = vision::SelectionPolicy::kHysteresis;
  else if (o.selection == "joint") sp.policy = vision::SelectionPolicy::kJoint;
  else if (o.selection != "paper") throw common::ConfigError("command line --selection", "", "expected paper, hysteresis or joint");
  const vision::MarkerDetector detector(layout);
  const vision::PoseEstimator poses(camera, layout);
  vision::MarkerSelector selector(layout, sp);
  int unreadable = 0;
  for (const auto& path : o.images) {
    Json line;
    line["image"] = path;
    const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      ++unreadable;
      line["ok"] = false;
      line["error"] = "cannot read the image";
      print_line(line);
      continue;
    }
    if (img.cols != camera.width || img.rows != camera.height) {
      ++unreadable;
      line["ok"] = false;
      line["error"] = "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                      ", the calibration is for " + std::to_string(camera.width) + "x" +
                      std::to_string(camera.height);
      print_line(line);
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto found = detector.detect(img);
    std::vector<vision::MarkerPose> solved;
    std::vector<const vision::DetectedMarker*> of;
    for (const auto& m : found.markers) {
      if (auto p = poses.solve(m, {})) {
        solved.push_back(*p);
        of.push_back(&m);
      }
    }
    std::optional<vision::MarkerPose> joint;
    if (sp.policy == vision::SelectionPolicy::kJoint) joint = poses.solve_joint(found.markers, {});
    double altitude = o.altitude_m;
    if (altitude < 0 && !solved.empty()) {
      // The camera's height over the plate, from the largest marker (the best conditioned).
      size_t big = 0;
      for (size_t i = 1; i < solved.size(); ++i) {
        if (layout.markers[solved[i].layout_indices[0]].side_m > layout.markers[solved[big].layout_indices[0]].side_m) big = i;
      }
      altitude = std::abs(solved[big].T_cam_target.inverse().translation().z());
    }
    const auto pick = selector.select(solved, altitude);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    line["ok"] = true;
    line["markers"] = Json::array();
    for (size_t i = 0; i < solved.size(); ++i) {
      const auto& m = *of[i];
      Json corners = Json::array();
      for (const auto& c : m.corners) corners.push_back({rounded(c.x, 3), rounded(c.y, 3)});
      line["markers"].push_back({{"id", m.id},
                                 {"side_px", rounded(m.side_px, 2)},
                                 {"corners_px", corners},
                                 {"pose", pose_json(solved[i])}});
    }
    if (joint) {
      line["selected"] = "joint";
      line["joint_pose"] = pose_json(*joint);
    } else if (pick) {
      line["selected"] = of[*pick]->id;
    } else {
      line["selected"] = nullptr;
    }
    line["altitude_m"] = rounded(altitude, 3);
    line["ignored_ids"] = found.ignored_ids;
    line["rejected"] =
        found.rejected_small + found.rejected_at_border + found.rejected_inconsistent;
    line["time_ms"] = rounded(ms, 3);
    print_line(line);
  }
  return unreadable == 0 ? 0 : 1;
}

int run_marker_command(const MarkerCommandOptions& o) {
  const auto layout = common::load_marker_layout(o.layout_file);
  if (o.dpi < 72 || o.dpi > 2400) throw common::ConfigError("command line --dpi", "", "expected a resolution in [72, 2400]");
  vision::MarkerSheet sheet;
  try {
    sheet = vision::make_marker_sheet(layout, o.paper);
  } catch (const std::invalid_argument& e) {
    throw common::ConfigError("command line --paper", "", e.what());
  }
  vision::write_marker_sheet(sheet, o.out, o.dpi);
  const auto files = vision::sheet_files(sheet, o.out);
  if (sheet.pages.size() == 1) {
    spdlog::info(
        "wrote {} ({} page, plate {:.0f} mm square); print at 100% and check the 100 mm bar", o.out,
        sheet.page_name, sheet.plate_mm);
  } else {
    spdlog::info(
        "wrote {} {} pages ({} rows of {}) in {}{}: the plate, {:.0f} mm square, in tiles; print "
        "each at 100%, check its 100 mm bar, cut at the marks on its left and top edges and lay "
        "the cut edges on the neighbours' marks",
        sheet.pages.size(), sheet.page_name, sheet.rows, sheet.columns, files.front(),
        files.size() > 1 ? " ... " + files.back() : "", sheet.plate_mm);
  }
  return 0;
}

int run_calibrate_command(const CalibrateCommandOptions& o) {
  vision::BoardSpec board;
  if (o.board == "charuco") board.kind = vision::BoardKind::kCharuco;
  else if (o.board != "chessboard") throw common::ConfigError("command line --board", "", "expected chessboard or charuco");
  if (o.squares_x < 3 || o.squares_y < 3) throw common::ConfigError("command line --squares", "", "expected at least 3x3 squares");
  if (!(o.square_m > 0) || (board.kind == vision::BoardKind::kCharuco && !(o.marker_m > 0 && o.marker_m < o.square_m))) {
    throw common::ConfigError("command line --square/--marker", "", "expected 0 < marker < square, in metres");
  }
  board.squares_x = o.squares_x;
  board.squares_y = o.squares_y;
  board.square_m = o.square_m;
  board.marker_m = o.marker_m;
  board.dictionary = o.dictionary;
  std::vector<std::pair<std::string, cv::Mat>> images;
  for (const auto& path : o.images) images.emplace_back(path, cv::imread(path, cv::IMREAD_GRAYSCALE));
  const auto r = vision::calibrate(images, board);
  for (const auto& s : r.skipped) spdlog::warn("skipped {}", s);
  vision::write_calibration(r, board, o.out);
  std::printf("calibrated from %zu of %zu images: RMS reprojection error %.3f px\n"
              "fx %.2f fy %.2f cx %.2f cy %.2f  k1 %.4f k2 %.4f p1 %.5f p2 %.5f k3 %.4f\nwritten to %s\n",
              r.images_used, o.images.size(), r.rms_reprojection_px, r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy,
              r.camera.dist[0], r.camera.dist[1], r.camera.dist[2], r.camera.dist[3], r.camera.dist[4], o.out.c_str());
  if (r.rms_reprojection_px > 1.0) spdlog::warn("an RMS error above 1 px suggests blurred images or a mis-measured board");
  return 0;
}

}  // namespace alight::ground_station
