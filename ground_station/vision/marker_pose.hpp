#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "ground_station/vision/marker_detector.hpp"

namespace alight::ground_station::vision {

// What is known before solving, to resolve the planar pose's two-fold ambiguity.
struct PoseHints {
  // The plate's up direction (target +z) in the camera frame, from the drone's attitude and the
  // plate being level; nullopt when the attitude is unknown.
  std::optional<Eigen::Vector3d> up_cam;
  // The last accepted pose of the target.
  std::optional<Eigen::Isometry3d> previous;
};

struct MarkerPose {
  std::vector<size_t> layout_indices;  // the markers it was solved from (one, or all for joint)
  Eigen::Isometry3d T_cam_target = Eigen::Isometry3d::Identity();
  double reprojection_px = 0;          // RMS over the corners, computed here with distortion
  bool ambiguous = false;              // the other solution scored within a factor 2: hints mattered
  bool fallback = false;               // IPPE gave nothing usable; an iterative solve did
};

// Choosing between IPPE's two solutions: each is scored by (error / corner_noise_px)^2 plus,
// when known, (angle to level / tilt_prior_rad)^2 and (angle to the previous pose /
// motion_prior_rad)^2; the lower score wins. Near nadir both solutions fit the corners about
// equally well, and a hard threshold on the error alone picks the wrong one on noisy corners.
struct PoseParams {
  double max_reprojection_px = 3.0;  // a solution fitting worse than this is refused
  double corner_noise_px = 0.5;
  double tilt_prior_rad = 10 * 3.14159265358979 / 180;
  double motion_prior_rad = 10 * 3.14159265358979 / 180;
};

// PnP of the detected markers (SOLVEPNP_IPPE_SQUARE on one marker, SOLVEPNP_IPPE on several).
// Guards against what OpenCV 4.6 returns on an exactly centred nadir view (NaN, or the flipped
// solution with an error of 0): non-finite and back-facing solutions are dropped, the
// reprojection error is computed here, and an iterative solve from the hints takes over.
class PoseEstimator {
 public:
  PoseEstimator(const common::CameraModel& camera, const common::MarkerLayout& layout, PoseParams params = {});

  std::optional<MarkerPose> solve(const DetectedMarker& m, const PoseHints& hints) const;
  std::optional<MarkerPose> solve_joint(const std::vector<DetectedMarker>& ms, const PoseHints& hints) const;

 private:
  std::optional<MarkerPose> solve_points(const std::vector<Eigen::Vector3d>& object_target,
                                         const std::vector<cv::Point2f>& pixels, bool square,
                                         const Eigen::Isometry3d& T_target_object, const PoseHints& hints) const;
  double rms_px(const Eigen::Isometry3d& T_cam_target, const std::vector<Eigen::Vector3d>& pts_target,
                const std::vector<cv::Point2f>& pixels) const;

  common::CameraModel camera_;
  common::MarkerLayout layout_;
  PoseParams params_;
};

enum class SelectionPolicy {
  kPaper,       // both seen: the largest above switch_altitude_m, the smallest below
  kHysteresis,  // the same with a band around the threshold, so the choice does not chatter
  kJoint,       // one PnP over every visible marker's corners with the known layout
};

struct SelectorParams {
  SelectionPolicy policy = SelectionPolicy::kPaper;
  double switch_altitude_m = 1.15;
  double hysteresis_m = 0.1;
};

// Chooses which marker's pose is the measurement. Stateful only for
// hysteresis.
class MarkerSelector {
 public:
  MarkerSelector(const common::MarkerLayout& layout, SelectorParams params) : layout_(layout), params_(params) {}
  // Index into `poses` of the chosen single-marker pose.
  std::optional<size_t> select(const std::vector<MarkerPose>& poses, double altitude_m);
  const SelectorParams& params() const { return params_; }

 private:
  common::MarkerLayout layout_;
  SelectorParams params_;
  bool prefer_large_ = true;
};

}  // namespace alight::ground_station::vision
