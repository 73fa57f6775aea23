#include "ground_station/vision/marker_pose.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace alight::ground_station::vision {

namespace {

Eigen::Isometry3d to_isometry(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(R, r);
  cv::cv2eigen(tvec, t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = r;
  T.translation() = t;
  return T;
}

bool finite(const Eigen::Isometry3d& T) { return T.matrix().allFinite(); }

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace

PoseEstimator::PoseEstimator(const common::CameraModel& camera, const common::MarkerLayout& layout, PoseParams params)
    : camera_(camera), layout_(layout), params_(params) {}

double PoseEstimator::rms_px(const Eigen::Isometry3d& T, const std::vector<Eigen::Vector3d>& pts,
                             const std::vector<cv::Point2f>& px) const {
  double s = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d p = T * pts[i];
    if (p.z() <= 0) return std::numeric_limits<double>::infinity();
    const Eigen::Vector2d q = camera_.project(p);
    s += (q - Eigen::Vector2d(px[i].x, px[i].y)).squaredNorm();
  }
  return std::sqrt(s / static_cast<double>(pts.size()));
}

std::optional<MarkerPose> PoseEstimator::solve_points(const std::vector<Eigen::Vector3d>& obj_target,
                                                      const std::vector<cv::Point2f>& px, bool square,
                                                      const Eigen::Isometry3d& T_target_object,
                                                      const PoseHints& hints) const {
  // Solve on undistorted, normalised points with an identity camera matrix: the distortion
  // model is applied once, here, the same way for every solver.
  std::vector<cv::Point2f> norm;
  for (const auto& p : px) {
    const Eigen::Vector2d n = camera_.undistort({p.x, p.y});
    norm.emplace_back(static_cast<float>(n.x()), static_cast<float>(n.y()));
  }
  const Eigen::Isometry3d T_object_target = T_target_object.inverse();
  std::vector<cv::Point3f> obj;
  for (const auto& p : obj_target) {
    const Eigen::Vector3d o = T_object_target * p;
    obj.emplace_back(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z()));
  }
  const cv::Mat I = cv::Mat::eye(3, 3, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::solvePnPGeneric(obj, norm, I, cv::noArray(), rvecs, tvecs, false,
                        square ? cv::SOLVEPNP_IPPE_SQUARE : cv::SOLVEPNP_IPPE);
  } catch (const cv::Exception&) {
    rvecs.clear();
  }
  struct Candidate {
    Eigen::Isometry3d T;
    double err;
  };
  std::vector<Candidate> ok;
  for (size_t i = 0; i < rvecs.size(); ++i) {
    const Eigen::Isometry3d T = to_isometry(rvecs[i], tvecs[i]) * T_object_target;
    // The plate's printed side must face the camera and lie in front of it.
    if (!finite(T) || T.translation().z() <= 0 || T.linear().col(2).dot(T.translation()) >= 0) continue;
    const double err = rms_px(T, obj_target, px);
    if (err <= params_.max_reprojection_px) ok.push_back({T, err});
  }
  MarkerPose out;
  if (!ok.empty()) {
    auto score = [&](const Candidate& c) {
      double s = std::pow(c.err / params_.corner_noise_px, 2);
      if (hints.up_cam) {
        const double tilt = std::acos(std::clamp(c.T.linear().col(2).dot(hints.up_cam->normalized()), -1.0, 1.0));
        s += std::pow(tilt / params_.tilt_prior_rad, 2);
      }
      if (hints.previous) s += std::pow(angle_between(c.T.linear(), hints.previous->linear()) / params_.motion_prior_rad, 2);
      return s;
    };
    std::sort(ok.begin(), ok.end(), [&](const Candidate& a, const Candidate& b) { return score(a) < score(b); });
    out.ambiguous = ok.size() > 1 && score(ok[1]) < 2 * score(ok[0]) + 1;
    out.T_cam_target = ok[0].T;
    out.reprojection_px = ok[0].err;
    return out;
  }
  // Nothing usable (the centred nadir trap, or a degenerate view): iterate from the hints.
  Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
  if (hints.previous) {
    guess = *hints.previous;
  } else {
    // Facing the camera, level if the attitude is known, at the distance the size implies.
    const Eigen::Vector3d up = hints.up_cam ? hints.up_cam->normalized() : Eigen::Vector3d(0, 0, -1);
    guess.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up).toRotationMatrix();
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& n : norm) c += Eigen::Vector2d(n.x, n.y);
    c /= static_cast<double>(norm.size());
    double extent_px = 0, extent_m = 0;
    for (size_t i = 0; i < px.size(); ++i) {
      extent_px = std::max(extent_px, static_cast<double>(cv::norm(px[i] - px[(i + 1) % px.size()])));
      extent_m = std::max(extent_m, (obj_target[i] - obj_target[(i + 1) % obj_target.size()]).norm());
    }
    const double z = extent_px > 0 ? camera_.fx * extent_m / extent_px : 1.0;
    guess.translation() = Eigen::Vector3d(c.x() * z, c.y() * z, z);
  }
  const Eigen::Isometry3d g = guess * T_target_object;
  cv::Mat R, rvec, tvec;
  Eigen::Matrix3d gr = g.linear();
  Eigen::Vector3d gt = g.translation();
  cv::eigen2cv(gr, R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(gt, tvec);
  try {
    cv::solvePnP(obj, norm, I, cv::noArray(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  const Eigen::Isometry3d T = to_isometry(rvec, tvec) * T_object_target;
  if (!finite(T) || T.translation().z() <= 0 || T.linear().col(2).dot(T.translation()) >= 0) return std::nullopt;
  out.T_cam_target = T;
  out.reprojection_px = rms_px(T, obj_target, px);
  out.fallback = true;
  if (out.reprojection_px > params_.max_reprojection_px) return std::nullopt;
  return out;
}

std::optional<MarkerPose> PoseEstimator::solve(const DetectedMarker& m, const PoseHints& hints) const {
  const auto& spec = layout_.markers[m.layout_index];
  const auto c = layout_.corners(m.layout_index);
  Eigen::Isometry3d T_target_marker = Eigen::Isometry3d::Identity();
  T_target_marker.linear() = Eigen::AngleAxisd(spec.rotation_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_target_marker.translation() = Eigen::Vector3d(spec.center_m.x(), spec.center_m.y(), 0);
  auto pose = solve_points({c.begin(), c.end()}, {m.corners.begin(), m.corners.end()}, true, T_target_marker, hints);
  if (pose) pose->layout_indices = {m.layout_index};
  return pose;
}

std::optional<MarkerPose> PoseEstimator::solve_joint(const std::vector<DetectedMarker>& ms, const PoseHints& hints) const {
  if (ms.empty()) return std::nullopt;
  if (ms.size() == 1) return solve(ms[0], hints);
  std::vector<Eigen::Vector3d> obj;
  std::vector<cv::Point2f> px;
  std::vector<size_t> indices;
  for (const auto& m : ms) {
    const auto c = layout_.corners(m.layout_index);
    obj.insert(obj.end(), c.begin(), c.end());
    px.insert(px.end(), m.corners.begin(), m.corners.end());
    indices.push_back(m.layout_index);
  }
  auto pose = solve_points(obj, px, false, Eigen::Isometry3d::Identity(), hints);
  if (pose) pose->layout_indices = indices;
  return pose;
}

std::optional<size_t> MarkerSelector::select(const std::vector<MarkerPose>& poses, double altitude_m) {
  if (poses.empty()) return std::nullopt;
  if (params_.policy == SelectionPolicy::kHysteresis) {
    if (prefer_large_ && altitude_m < params_.switch_altitude_m - params_.hysteresis_m) prefer_large_ = false;
    if (!prefer_large_ && altitude_m > params_.switch_altitude_m + params_.hysteresis_m) prefer_large_ = true;
  } else {
    prefer_large_ = altitude_m > params_.switch_altitude_m;
  }
  size_t best = 0;
  for (size_t i = 1; i < poses.size(); ++i) {
    const double side_i = layout_.markers[poses[i].layout_indices.front()].side_m;
    const double side_b = layout_.markers[poses[best].layout_indices.front()].side_m;
    if (prefer_large_ ? side_i > side_b : side_i < side_b) best = i;
  }
  return best;
}

}  // namespace alight::ground_station::vision
