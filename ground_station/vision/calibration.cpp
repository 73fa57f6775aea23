#include "ground_station/vision/calibration.hpp"

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "common/marker_layout.hpp"

namespace alight::ground_station::vision {

namespace {

cv::Ptr<cv::aruco::Dictionary> dictionary_of(const std::string& name) {
  common::MarkerLayout l;
  l.dictionary = name;
  if (l.dictionary_id() < 0) throw std::runtime_error("unknown ArUco dictionary " + name);
  return cv::aruco::getPredefinedDictionary(l.dictionary_id());
}

}  // namespace

CalibrationResult calibrate(const std::vector<std::pair<std::string, cv::Mat>>& images, const BoardSpec& board,
                            size_t min_images) {
  CalibrationResult out;
  cv::Size size;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> pixels;
  std::vector<cv::Mat> charuco_corners, charuco_ids;
  cv::Ptr<cv::aruco::CharucoBoard> charuco;
  if (board.kind == BoardKind::kCharuco) {
    charuco = cv::aruco::CharucoBoard::create(board.squares_x, board.squares_y, static_cast<float>(board.square_m),
                                              static_cast<float>(board.marker_m), dictionary_of(board.dictionary));
  }
  const cv::Size inner(board.squares_x - 1, board.squares_y - 1);
  for (const auto& [name, img] : images) {
    if (img.empty()) {
      out.skipped.push_back(name + ": cannot read the image");
      continue;
    }
    if (size.area() == 0) size = img.size();
    if (img.size() != size) {
      out.skipped.push_back(name + ": size differs from the first image's");
      continue;
    }
    if (board.kind == BoardKind::kChessboard) {
      std::vector<cv::Point2f> corners;
      if (!cv::findChessboardCorners(img, inner, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
        out.skipped.push_back(name + ": board not found");
        continue;
      }
      cv::cornerSubPix(img, corners, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::MAX_ITER, 50, 0.001));
      std::vector<cv::Point3f> obj;
      for (int r = 0; r < inner.height; ++r) {
        for (int c = 0; c < inner.width; ++c) {
          obj.emplace_back(static_cast<float>(c * board.square_m), static_cast<float>(r * board.square_m), 0.f);
        }
      }
      object.push_back(obj);
      pixels.push_back(corners);
    } else {
      std::vector<int> ids;
      std::vector<std::vector<cv::Point2f>> marker_corners;
      cv::aruco::detectMarkers(img, charuco->dictionary, marker_corners, ids);
      cv::Mat cc, ci;
      if (ids.empty() || cv::aruco::interpolateCornersCharuco(marker_corners, ids, img, charuco, cc, ci) < 6) {
        out.skipped.push_back(name + ": fewer than 6 board corners found");
        continue;
      }
      charuco_corners.push_back(cc);
      charuco_ids.push_back(ci);
    }
    ++out.images_used;
  }
  if (out.images_used < min_images) {
    throw std::runtime_error("the board was found in " + std::to_string(out.images_used) + " image(s); at least " +
                             std::to_string(min_images) + " are needed, from varied angles");
  }
  cv::Mat K, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  if (board.kind == BoardKind::kChessboard) {
    out.rms_reprojection_px = cv::calibrateCamera(object, pixels, size, K, dist, rvecs, tvecs);
  } else {
    out.rms_reprojection_px =
        cv::aruco::calibrateCameraCharuco(charuco_corners, charuco_ids, charuco, size, K, dist, rvecs, tvecs);
  }
  out.camera.width = size.width;
  out.camera.height = size.height;
  out.camera.fx = K.at<double>(0, 0);
  out.camera.fy = K.at<double>(1, 1);
  out.camera.cx = K.at<double>(0, 2);
  out.camera.cy = K.at<double>(1, 2);
  for (int i = 0; i < 5 && i < static_cast<int>(dist.total()); ++i) out.camera.dist[static_cast<size_t>(i)] = dist.at<double>(i);
  return out;
}

void write_camera_keys(cv::FileStorage& fs, const CalibrationResult& r) {
  const auto& c = r.camera;
  fs << "image_width" << c.width << "image_height" << c.height;
  fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  fs << "distortion_coefficients" << (cv::Mat_<double>(1, 5) << c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]);
  fs << "rms_reprojection_error_px" << r.rms_reprojection_px;
  fs << "images_used" << static_cast<int>(r.images_used);
}

void write_calibration(const CalibrationResult& r, const BoardSpec& board,
                       const std::string& path) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw std::runtime_error("cannot write " + path);
  write_camera_keys(fs, r);
  fs << "board" << (board.kind == BoardKind::kChessboard ? "chessboard" : "charuco");
  fs << "board_squares" << (cv::Mat_<int>(1, 2) << board.squares_x, board.squares_y);
  fs << "board_square_m" << board.square_m;
}

}  // namespace alight::ground_station::vision
