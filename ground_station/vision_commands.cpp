#include "ground_station/vision_commands.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "common/params.hpp"
#include "ground_station/vision/calibration.hpp"
#include "ground_station/vision/marker_detector.hpp"
#include "ground_station/vision/marker_pose.hpp"
#include "ground_station/vision/marker_sheet.hpp"

namespace alight::ground_station {

namespace {

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
      continue;
    }
    o += c;
  }
  return o + "\"";
}

std::string pose_json(const vision::MarkerPose& p) {
  const Eigen::Quaterniond q(p.T_cam_target.linear());
  const Eigen::Vector3d t = p.T_cam_target.translation();
  char b[256];
  std::snprintf(b, sizeof b,
                "{\"t_cam_target_m\":[%.5f,%.5f,%.5f],\"q_cam_target_wxyz\":[%.6f,%.6f,%.6f,%.6f],"
                "\"reprojection_px\":%.3f,\"ambiguous\":%s,\"fallback\":%s}",
                t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z(), p.reprojection_px, p.ambiguous ? "true" : "false",
                p.fallback ? "true" : "false");
  return b;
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
    std::ostringstream line;
    line << "{\"image\":" << json_string(path);
    const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      ++unreadable;
      std::printf("%s,\"ok\":false,\"error\":\"cannot read the image\"}\n", line.str().c_str());
      continue;
    }
    if (img.cols != camera.width || img.rows != camera.height) {
      ++unreadable;
      std::printf("%s,\"ok\":false,\"error\":\"image is %dx%d, the calibration is for %dx%d\"}\n", line.str().c_str(),
                  img.cols, img.rows, camera.width, camera.height);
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
    line << ",\"ok\":true,\"markers\":[";
    for (size_t i = 0; i < solved.size(); ++i) {
      const auto& m = *of[i];
      char head[96];
      std::snprintf(head, sizeof head, "%s{\"id\":%d,\"side_px\":%.2f,\"corners_px\":[", i ? "," : "", m.id, m.side_px);
      line << head;
      for (int k = 0; k < 4; ++k) {
        char c[48];
        std::snprintf(c, sizeof c, "%s[%.3f,%.3f]", k ? "," : "", m.corners[k].x, m.corners[k].y);
        line << c;
      }
      line << "],\"pose\":" << pose_json(solved[i]) << "}";
    }
    line << "],\"selected\":";
    if (joint) {
      line << "\"joint\",\"joint_pose\":" << pose_json(*joint);
    } else if (pick) {
      line << of[*pick]->id;
    } else {
      line << "null";
    }
    char tail[160];
    std::snprintf(tail, sizeof tail, ",\"altitude_m\":%.3f,\"ignored_ids\":%u,\"rejected\":%u,\"time_ms\":%.3f}", altitude,
                  found.ignored_ids, found.rejected_small + found.rejected_at_border + found.rejected_inconsistent, ms);
    line << tail;
    std::printf("%s\n", line.str().c_str());
  }
  return unreadable == 0 ? 0 : 1;
}

int run_marker_command(const MarkerCommandOptions& o) {
  const auto layout = common::load_marker_layout(o.layout_file);
  if (o.dpi < 72 || o.dpi > 2400) throw common::ConfigError("command line --dpi", "", "expected a resolution in [72, 2400]");
  const auto sheet = vision::make_marker_sheet(layout);
  vision::write_marker_sheet(sheet, o.out, o.dpi);
  spdlog::info("wrote {} ({} page, plate {:.0f} mm square); print at 100% and check the 100 mm bar", o.out, sheet.page_name,
               sheet.plate_mm);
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
