#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "common/camera_model.hpp"
#include "common/pose_track.hpp"

// The rig's own errors, estimated from a flight over the marker: where the camera sits in the
// drone's mocap body (a hand-eye problem: the marker's corners in each image against the
// drone's and the platform's mocap poses), the time offset between the images' stamps and the
// mocap, and where the marker sits in the platform's mocap body. Pure: views and pose tracks
// in, an estimate with its uncertainty or a refusal naming the motion that is missing out.
namespace alight::ground_station::rig {

using common::PoseTrack;

// One image in which the marker was found.
struct View {
  int64_t stamp_ns = 0;                        // the image's capture stamp, on the tracks' timeline
  std::vector<Eigen::Vector3d> object_points;  // the markers' corners, in the target frame
  std::vector<Eigen::Vector2d> pixels;         // where the image shows them (distorted pixels)
  Eigen::Isometry3d T_cam_target = Eigen::Isometry3d::Identity();  // the PnP pose from them
};

// What is estimated.
struct Rig {
  Eigen::Isometry3d T_body_cam =
      Eigen::Isometry3d::Identity();  // the camera in the drone's mocap body
  double stamp_offset_s = 0;          // an image's stamp minus the instant it shows
  // The marker's frame in the platform's mocap body. Estimated as a turn about the body's z
  // and a shift in its x-y plane on top of the nominal one; a shift along z cannot be told
  // from the camera's own along the drone body's z.
  Eigen::Isometry3d T_platform_target = Eigen::Isometry3d::Identity();
};

struct Residuals {
  double reprojection_px = 0;  // RMS over every corner
  // RMS over the views: the marker by the camera (PnP) minus by the platform's mocap.
  double position_cm = 0;
};

struct RigSolution {
  Rig rig;
  // One standard deviation of each value, in this order: the mount's turn about the body's x,
  // y and z (deg), its position in the body (x, y, z, m), the stamp offset (s), the marker's
  // turn in the platform body (deg) and its x and y there (m); then the camera's own, with
  // RigOptions::intrinsics (else 0: held at the camera given): fx, fy, cx, cy (px), k1, k2
  // (k2 always held).
  static constexpr int kParams = 16;
  std::array<double, kParams> sigma{};
  common::CameraModel camera;  // the camera it was solved with: the one given, or the one estimated
  Residuals before, after;     // with the nominal rig and the given camera, and with these
  size_t views_used = 0, views_dropped = 0;
};

struct RigOptions {
  double offset_search_s = 0.15;  // the stamp offset is searched over +- this, then refined
  double offset_step_s = 0.005;
  size_t min_views = 30;
  // An estimate less certain than this (one standard deviation) is refused, naming the motion
  // that would settle it.
  double max_sigma_deg = 0.1, max_sigma_m = 0.0025, max_sigma_s = 0.001;
  double max_rms_px = 2.0;  // after calibration: worse, and no one rig explains the views
  // Also the camera's focal lengths, principal point and first radial distortion term, k1
  // (the mocap's distances fix the scale that a nearly level marker alone would leave open; k2
  // stays the camera file's).
  bool intrinsics = false;
  double max_sigma_focal_px = 1.0, max_sigma_centre_px = 1.0;
  double max_sigma_corner_px = 0.5;  // the distortion's spread, by what it moves the image's corner
};

struct Refusal {
  std::string why;
};

// From the nominal rig (the mount as configured, no offsets) to the one that best explains the
// views, by Levenberg-Marquardt on the corners' reprojection error; views fitting far worse
// than the rest (a wrong detection) are dropped once.
std::variant<RigSolution, Refusal> calibrate(const common::CameraModel& camera,
                                             const std::vector<View>& views, const PoseTrack& drone,
                                             const PoseTrack& platform, const Rig& nominal,
                                             const RigOptions& options = {});

}  // namespace alight::ground_station::rig
