#include "common/camera_model.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "common/params.hpp"

namespace alight::common {

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& p) const {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const auto& [k1, k2, p1, p2, k3] = dist;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {fx * xd + cx, fy * yd + cy};
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& px) const {
  const double xd = (px.x() - cx) / fx, yd = (px.y() - cy) / fy;
  double x = xd, y = yd;
  const auto& [k1, k2, p1, p2, k3] = dist;
  // Fixed-point iteration, as cv::undistortPoints does; converges for calibrated lenses
  // within their field of view.
  for (int i = 0; i < 20; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return {x, y};
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool CameraModel::has_distortion() const {
  for (double d : dist) {
    if (d != 0) return true;
  }
  return false;
}

namespace {

std::vector<double> matrix_data(const YAML::Node& root, const std::string& key, const std::string& path,
                                size_t min_count, size_t max_count) {
  const YAML::Node m = root[key];
  if (!m) throw ConfigError(path, key, "missing");
  const YAML::Node data = m["data"];
  if (!data || !data.IsSequence()) throw ConfigError(path, key, "expected an opencv-matrix with a data list");
  std::vector<double> out;
  for (const auto& v : data) {
    try {
      out.push_back(v.as<double>());
    } catch (const YAML::Exception&) {
      throw ConfigError(path, key, "expected numbers in data, got '" + v.Scalar() + "'");
    }
    if (!std::isfinite(out.back())) throw ConfigError(path, key, "expected finite numbers");
  }
  if (out.size() < min_count || out.size() > max_count) {
    throw ConfigError(path, key, "expected " + std::to_string(min_count) + " to " + std::to_string(max_count) +
                                     " numbers, got " + std::to_string(out.size()));
  }
  return out;
}

}  // namespace

CameraModel load_camera_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "", "cannot open the camera calibration for reading");
  std::stringstream text;
  std::string line;
  // cv::FileStorage starts with "%YAML:1.0", which is not a directive yaml-cpp accepts.
  bool first = true;
  while (std::getline(in, line)) {
    if (first && line.rfind("%YAML", 0) == 0) {
      first = false;
      continue;
    }
    first = false;
    text << line << '\n';
  }
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", "not valid YAML: " + e.msg);
  }
  CameraModel c;
  auto integer = [&](const char* key) {
    const YAML::Node n = root[key];
    if (!n) throw ConfigError(path, key, "missing");
    int v = 0;
    try {
      v = n.as<int>();
    } catch (const YAML::Exception&) {
      throw ConfigError(path, key, "expected an integer, got '" + n.Scalar() + "'");
    }
    if (v < 16 || v > 8192) throw ConfigError(path, key, "expected an integer in [16, 8192], got " + std::to_string(v));
    return v;
  };
  c.width = integer("image_width");
  c.height = integer("image_height");
  const auto k = matrix_data(root, "camera_matrix", path, 9, 9);
  c.fx = k[0];
  c.cx = k[2];
  c.fy = k[4];
  c.cy = k[5];
  if (!(c.fx > 0 && c.fy > 0) || k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1) {
    throw ConfigError(path, "camera_matrix", "expected [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  }
  if (c.cx < 0 || c.cx > c.width || c.cy < 0 || c.cy > c.height) {
    throw ConfigError(path, "camera_matrix", "expected the principal point inside the image");
  }
  const auto d = matrix_data(root, "distortion_coefficients", path, 4, 5);
  for (size_t i = 0; i < d.size(); ++i) c.dist[i] = d[i];
  return c;
}

}  // namespace alight::common
