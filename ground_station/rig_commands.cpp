#include "ground_station/rig_commands.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/cli.hpp"
#include "common/quaternion.hpp"
#include "ground_station/ground_setup.hpp"
#include "ground_station/log_commands.hpp"
#include "ground_station/rig/rig_calibration.hpp"
#include "ground_station/vision/calibration.hpp"
#include "ground_station/vision/marker_detector.hpp"
#include "ground_station/vision/marker_pose.hpp"
#include "protocol/image_codec.hpp"

namespace alight::ground_station {

namespace lg = protocol::log;

namespace {

// Each log's times are moved this far from the one before, so that the tracks of two flights
// (on clocks that may overlap) are never interpolated across.
constexpr int64_t kLogSpacingNs = 1'000'000'000'000'000;

struct Flights {
  std::vector<rig::View> views;
  rig::PoseTrack drone, platform;
  std::optional<Eigen::Matrix3d> platform_attitude;  // the first platform sample's
  size_t images = 0;
};

Eigen::Isometry3d pose_of(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = p;
  return T;
}

// The drone's log: the images it sent, the marker found in each as the station finds it, and
// both bodies' mocap poses as they reached the drone, all on the drone's clock. false with a
// message where the file is not such a log.
bool read_flight(const std::string& file, int64_t shift_ns, const GroundSetup& setup, Flights& out,
                 std::string& error) {
  vision::MarkerDetector detector(setup.layout);
  const vision::PoseEstimator poses(setup.camera, setup.layout);
  protocol::ImageDecoder decoder;
  std::vector<uint8_t> gray;
  vision::Detections previous;
  bool first = true, drones = false;
  const auto stats = each_record(file, [&](const lg::Record& r) {
    if (!error.empty()) return;
    if (const auto* h = std::get_if<lg::Header>(&r); h && first) {
      drones = h->program.rfind("drone_app", 0) == 0;
      if (!drones) {
        error = file + " is " + (h->program.empty() ? "not drone_app's" : h->program + "'s") +
                " log: calibrate-rig reads drone_app's (drone_app --record DIR), whose images and "
                "mocap poses share "
                "the drone's clock";
      }
    }
    first = false;
    // A file that does not begin as drone_app's log begins is not read as one.
    if (!drones) return;
    if (const auto* mo = std::get_if<lg::MocapRecord>(&r)) {
      if (mo->body == "drone") out.drone.add(mo->time_ns + shift_ns, mo->p_world, mo->q_world_body);
      if (mo->body == "target") {
        out.platform.add(mo->time_ns + shift_ns, mo->p_world, mo->q_world_body);
        if (!out.platform_attitude)
          out.platform_attitude = mo->q_world_body.normalized().toRotationMatrix();
      }
      return;
    }
    const auto* m = std::get_if<lg::MessageRecord>(&r);
    if (!m || m->direction != lg::Direction::kSent) return;
    const auto* frame = std::get_if<protocol::ImageFrame>(&m->message);
    if (!frame || frame->width != setup.camera.width || frame->height != setup.camera.height)
      return;
    ++out.images;
    if (decoder.to_gray(*frame, gray)) return;
    const cv::Mat img(frame->height, frame->width, CV_8UC1, gray.data());
    const auto found = detector.detect(img, std::nullopt, &previous);
    previous = found;
    rig::View v;
    v.stamp_ns = frame->capture_time_ns + shift_ns;
    std::vector<vision::DetectedMarker> refined;
    for (const auto& d : found.markers) {
      if (!d.refined) continue;
      refined.push_back(d);
      const auto corners = setup.layout.corners(d.layout_index);
      for (size_t k = 0; k < 4; ++k) {
        v.object_points.push_back(corners[k]);
        v.pixels.emplace_back(d.corners[k].x, d.corners[k].y);
      }
    }
    if (refined.empty()) return;
    const auto pose = poses.solve_joint(refined, {});
    if (!pose) return;
    v.T_cam_target = pose->T_cam_target;
    out.views.push_back(std::move(v));
  });
  if (!stats && error.empty()) error = "cannot read " + file;
  if (error.empty() && !drones)
    error = file + " does not begin with a log's header: it is not a drone_app log";
  return error.empty();
}

}  // namespace

int run_calibrate_rig(const CalibrateRigOptions& o) {
  const auto setup = load_ground_setup(o.config_file, "kf_paper_moving.yaml", o.overrides);
  // Before reading the logs, not after.
  if (!o.intrinsics_out.empty() && std::filesystem::exists(o.intrinsics_out) && !o.force) {
    spdlog::critical("calibrate-rig: {} exists: --force replaces it", o.intrinsics_out);
    return common::kExitFailure;
  }
  Flights flights;
  for (size_t i = 0; i < o.files.size(); ++i) {
    std::string error;
    if (!read_flight(o.files[i], static_cast<int64_t>(i) * kLogSpacingNs, setup, flights, error)) {
      spdlog::critical("calibrate-rig: {}", error);
      return common::kExitFailure;
    }
  }
  flights.drone.sort();
  flights.platform.sort();
  rig::Rig nominal;
  nominal.T_body_cam = pose_of(setup.extrinsics.t_body_cam, setup.extrinsics.q_body_cam);
  // The marker's frame has z out of the printed page, up; a platform body defined with z down
  // (as the world's is) is turned over about its x to it.
  if (flights.platform_attitude &&
      (*flights.platform_attitude * Eigen::Vector3d::UnitZ()).z() > 0) {
    nominal.T_platform_target.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  }
  std::printf(
      "calibrate-rig: %zu image(s) in %zu log(s), the marker found in %zu; %zu drone and %zu "
      "platform poses\n",
      flights.images, o.files.size(), flights.views.size(), flights.drone.size(),
      flights.platform.size());
  rig::RigOptions options;
  options.intrinsics = !o.intrinsics_out.empty();
  const auto result = rig::calibrate(setup.camera, flights.views, flights.drone, flights.platform,
                                     nominal, options);
  if (const auto* r = std::get_if<rig::Refusal>(&result)) {
    std::printf("calibrate-rig: cannot calibrate: %s\n", r->why.c_str());
    return common::kExitFailure;
  }
  const auto& s = std::get<rig::RigSolution>(result);
  const auto& sg = s.sigma;
  std::printf(
      "  %zu images used, %zu left out (poses missing around them, or a fit far worse than the "
      "rest)\n",
      s.views_used, s.views_dropped);
  std::printf("                       configured   calibrated\n");
  std::printf("  reprojection         %7.2f px   %7.2f px   (RMS over the corners)\n",
              s.before.reprojection_px, s.after.reprojection_px);
  // The marker by the camera is each image's PnP pose, solved through the configured camera.
  std::printf(
      "  marker position      %7.2f cm   %7.2f cm   (RMS: by the camera%s minus by the platform's "
      "mocap)\n",
      s.before.position_cm, s.after.position_cm,
      options.intrinsics ? " through the configured intrinsics" : "");
  const Eigen::Vector3d w =
      common::rotation_vector(
          Eigen::Quaterniond(s.rig.T_body_cam.linear() * nominal.T_body_cam.linear().transpose())) /
      common::kRadPerDeg;
  std::printf("  camera in the drone's mocap body, from the configured mount:\n");
  std::printf(
      "    turned             %+.3f, %+.3f, %+.3f deg about the body's x, y, z (+- %.3f, %.3f, "
      "%.3f)\n",
      w.x(), w.y(), w.z(), sg[0], sg[1], sg[2]);
  const Eigen::Vector3d t = s.rig.T_body_cam.translation();
  std::printf("    at                 [%.4f, %.4f, %.4f] m (+- %.4f, %.4f, %.4f)\n", t.x(), t.y(),
              t.z(), sg[3], sg[4], sg[5]);
  std::printf(
      "  stamp offset         %+.1f ms (+- %.1f): an image's stamp is this late for the instant it "
      "shows\n",
      1e3 * s.rig.stamp_offset_s, 1e3 * sg[6]);
  const Eigen::Isometry3d shift = s.rig.T_platform_target * nominal.T_platform_target.inverse();
  const double marker_yaw_deg =
      common::yaw_of(Eigen::Quaterniond(shift.linear())) / common::kRadPerDeg;
  std::printf(
      "  marker in the platform's mocap body: turned %+.2f deg about its z (+- %.2f), at x %+.4f y "
      "%+.4f m "
      "(+- %.4f, %.4f)\n",
      marker_yaw_deg, sg[7], shift.translation().x(), shift.translation().y(), sg[8], sg[9]);
  if (options.intrinsics) {
    const auto& c = s.camera;
    const auto& g = setup.camera;
    std::printf("  the camera's own, from its calibration file's:\n");
    std::printf("    fx %.2f fy %.2f px (+- %.2f, %.2f), from %.2f %.2f\n", c.fx, c.fy, sg[10],
                sg[11], g.fx, g.fy);
    std::printf("    cx %.2f cy %.2f px (+- %.2f, %.2f), from %.2f %.2f\n", c.cx, c.cy, sg[12],
                sg[13], g.cx, g.cy);
    std::printf("    k1 %+.4f (+- %.4f), from %+.4f; k2 kept at the file's %+.4f\n", c.dist[0],
                sg[14], g.dist[0], g.dist[1]);
    vision::CalibrationResult cal;
    cal.camera = c;
    cal.rms_reprojection_px = s.after.reprojection_px;
    cal.images_used = s.views_used;
    cv::FileStorage fs(o.intrinsics_out, cv::FileStorage::WRITE);
    if (!fs.isOpened()) {
      spdlog::critical("calibrate-rig: cannot write {}", o.intrinsics_out);
      return common::kExitFailure;
    }
    vision::write_camera_keys(fs, cal);
    fs << "calibrated_from"
       << "the landing marker's corners in flight, with the mocap (ground_station calibrate-rig)";
    fs.release();
    std::printf("  wrote %s: the ground station reads it with --set camera.calibration=%s\n",
                o.intrinsics_out.c_str(), o.intrinsics_out.c_str());
  }
  Eigen::Quaterniond q(s.rig.T_body_cam.linear());
  if (q.w() < 0) q.coeffs() *= -1;
  std::printf(
      "\nThe camera's mount, for the ground station's camera section (or its command line):\n");
  std::printf(
      "  --set camera.q_body_cam=[%.6f,%.6f,%.6f,%.6f] --set camera.t_body_cam=[%.4f,%.4f,%.4f]\n",
      q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z());
  // The offset is against the poses' arrival on the drone, which is where drone_app pairs them.
  std::printf(
      "The images' stamps and the marker in the platform's body, for drone_app's runner section "
      "(or its command line):\n"
      "  --set runner.pose_at_stamp=true --set runner.stamp_offset_s=%.4f"
      " --set runner.target_marker_offset_m=[%.4f,%.4f] --set runner.target_marker_yaw_deg=%.2f\n",
      s.rig.stamp_offset_s, shift.translation().x(), shift.translation().y(), marker_yaw_deg);
  return common::kExitOk;
}

}  // namespace alight::ground_station
