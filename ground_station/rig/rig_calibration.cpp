#include "ground_station/rig/rig_calibration.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "common/median.hpp"
#include "common/quaternion.hpp"

namespace alight::ground_station::rig {

namespace {

constexpr int kN = RigSolution::kParams;
constexpr int kOffset = 6;       // the stamp offset's index
constexpr int kIntrinsics = 10;  // the first of the camera's own
using Params = Eigen::Matrix<double, kN, 1>;

// The unknowns as increments on the nominal rig, scaled so that each is of order one: mrad
// (the mount's rotation about the body's axes, the marker's about the platform's z), mm and ms.
Rig rig_of(const Rig& nominal, const Params& x) {
  Rig r = nominal;
  // A rotation vector w is the quaternion exp(w / 2).
  r.T_body_cam.linear() =
      common::quat_exp(0.5e-3 * x.segment<3>(0)).toRotationMatrix() * nominal.T_body_cam.linear();
  r.T_body_cam.translation() = nominal.T_body_cam.translation() + 1e-3 * x.segment<3>(3);
  r.stamp_offset_s = nominal.stamp_offset_s + 1e-3 * x[kOffset];
  // In the platform body's axes.
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.linear() = Eigen::AngleAxisd(1e-3 * x[7], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  shift.translation() = Eigen::Vector3d(1e-3 * x[8], 1e-3 * x[9], 0);
  r.T_platform_target = shift * nominal.T_platform_target;
  return r;
}

// The camera's own unknowns as increments on the given camera: px, and hundredths for k1, k2.
common::CameraModel camera_of(const common::CameraModel& given, const Params& x) {
  common::CameraModel c = given;
  c.fx += x[kIntrinsics];
  c.fy += x[kIntrinsics + 1];
  c.cx += x[kIntrinsics + 2];
  c.cy += x[kIntrinsics + 3];
  c.dist[0] += 0.01 * x[kIntrinsics + 4];
  c.dist[1] += 0.01 * x[kIntrinsics + 5];
  return c;
}

// Where a rig puts the camera and the marker at the instant a view shows.
struct Placed {
  Eigen::Isometry3d world_cam, world_target;
  Eigen::Isometry3d cam_target() const { return world_cam.inverse() * world_target; }
};

std::optional<Placed> placed(const View& v, const Rig& r, const PoseTrack& drone,
                             const PoseTrack& platform) {
  const int64_t t = v.stamp_ns - std::llround(r.stamp_offset_s * 1e9);
  const auto d = drone.at(t);
  const auto p = platform.at(t);
  if (!d || !p) return std::nullopt;
  return Placed{*d * r.T_body_cam, *p * r.T_platform_target};
}

// The corners' reprojection errors of the views under a rig: two values a corner. A view
// whose poses cannot be had (the offset walked off the tracks) or whose marker falls behind
// the camera counts as far off.
struct Reprojection {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;

  common::CameraModel camera;  // as given: the increments are on it
  std::vector<const View*> views;
  const PoseTrack* drone;
  const PoseTrack* platform;
  Rig nominal;
  // The parameters held where they are (the stamp offset, while it is searched) and their values.
  std::array<bool, kN> held{};
  Params held_values = Params::Zero();
  int n_values = 0;

  int inputs() const { return static_cast<int>(std::count(held.begin(), held.end(), false)); }
  int values() const { return n_values; }

  Params full(const Eigen::VectorXd& free) const {
    Params x = held_values;
    for (int i = 0, k = 0; i < kN; ++i) {
      if (!held[static_cast<size_t>(i)]) x[i] = free[k++];
    }
    return x;
  }
  Eigen::VectorXd free_of(const Params& x) const {
    Eigen::VectorXd free(inputs());
    for (int i = 0, k = 0; i < kN; ++i) {
      if (!held[static_cast<size_t>(i)]) free[k++] = x[i];
    }
    return free;
  }
  Eigen::VectorXd residual(const Params& x) const {
    Eigen::VectorXd r;
    (*this)(free_of(x), r);
    return r;
  }

  int operator()(const Eigen::VectorXd& free, Eigen::VectorXd& f) const {
    const Params x = full(free);
    const Rig r = rig_of(nominal, x);
    const common::CameraModel cam = camera_of(camera, x);
    f.resize(n_values);
    int k = 0;
    for (const View* v : views) {
      const auto where = placed(*v, r, *drone, *platform);
      const Eigen::Isometry3d T_cam_target =
          where ? where->cam_target() : Eigen::Isometry3d::Identity();
      for (size_t i = 0; i < v->object_points.size(); ++i) {
        const Eigen::Vector3d p = T_cam_target * v->object_points[i];
        if (!where || p.z() < 0.01) {
          f[k++] = 100;
          f[k++] = 100;
          continue;
        }
        const Eigen::Vector2d e = cam.project(p) - v->pixels[i];
        f[k++] = e.x();
        f[k++] = e.y();
      }
    }
    return 0;
  }
};

Reprojection problem(const common::CameraModel& camera, const std::vector<const View*>& views,
                     const PoseTrack& drone, const PoseTrack& platform, const Rig& nominal,
                     bool intrinsics) {
  Reprojection f;
  // k2 (the last) is held at the camera's file: a flight over one marker seldom sees it far
  // enough out to tell it (the calibration flight leaves it 0.6 px uncertain at the image's
  // corner in the simulator).
  for (int i = kIntrinsics; i < kN; ++i)
    f.held[static_cast<size_t>(i)] = !intrinsics || i == kN - 1;
  f.camera = camera;
  f.views = views;
  f.drone = &drone;
  f.platform = &platform;
  f.nominal = nominal;
  for (const View* v : views) f.n_values += 2 * static_cast<int>(v->object_points.size());
  return f;
}

// Levenberg-Marquardt (Eigen's MINPACK port) on central differences, from x's free values.
Params solve(const Reprojection& f, const Params& x0) {
  Eigen::VectorXd free = f.free_of(x0);
  Eigen::NumericalDiff<Reprojection, Eigen::Central> diff(f, 1e-8);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Reprojection, Eigen::Central>> lm(diff);
  lm.parameters.maxfev = 400;
  lm.minimize(free);
  return f.full(free);
}

Residuals residuals(const common::CameraModel& camera, const std::vector<const View*>& views,
                    const PoseTrack& drone, const PoseTrack& platform, const Rig& r) {
  double px2 = 0, pos2 = 0;
  size_t corners = 0, n = 0;
  for (const View* v : views) {
    const auto where = placed(*v, r, drone, platform);
    if (!where) continue;
    const Eigen::Isometry3d T_cam_target = where->cam_target();
    for (size_t i = 0; i < v->object_points.size(); ++i) {
      const Eigen::Vector3d p = T_cam_target * v->object_points[i];
      if (p.z() < 0.01) continue;
      px2 += (camera.project(p) - v->pixels[i]).squaredNorm();
      ++corners;
    }
    pos2 += ((where->world_cam * v->T_cam_target).translation() - where->world_target.translation())
                .squaredNorm();
    ++n;
  }
  Residuals out;
  out.reprojection_px = corners ? std::sqrt(px2 / static_cast<double>(corners)) : 0;
  out.position_cm = n ? 100 * std::sqrt(pos2 / static_cast<double>(n)) : 0;
  return out;
}

// Each view's RMS reprojection error under x.
std::vector<double> view_errors(const Reprojection& f, const Params& x) {
  const Eigen::VectorXd r = f.residual(x);
  std::vector<double> out;
  int k = 0;
  for (const View* v : f.views) {
    const int m = 2 * static_cast<int>(v->object_points.size());
    out.push_back(std::sqrt(r.segment(k, m).squaredNorm() / std::max(1, m / 2)));
    k += m;
  }
  return out;
}

// One standard deviation of each free parameter (in the scaled units; 0 for a held one), from
// the Jacobian at x and the residuals' own spread; infinite along a direction the views do not
// constrain.
Params sigmas(const Reprojection& f, const Params& x) {
  const int n = f.inputs();
  Eigen::NumericalDiff<Reprojection, Eigen::Central> diff(f, 1e-8);
  Eigen::MatrixXd J(f.values(), n);
  diff.df(f.free_of(x), J);
  const Eigen::VectorXd r = f.residual(x);
  const double s2 = r.squaredNorm() / std::max(1, f.values() - n);
  const Eigen::MatrixXd H = J.transpose() * J;
  // Through the eigen-decomposition: a direction with (nearly) no information gets an
  // infinite spread instead of a number from a failed inverse.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
  const double top = eig.eigenvalues().maxCoeff();
  Eigen::VectorXd inv(n);
  for (int i = 0; i < n; ++i) {
    const double l = eig.eigenvalues()[i];
    inv[i] = l > 1e-12 * top ? 1 / l : std::numeric_limits<double>::infinity();
  }
  Params out = Params::Zero();
  for (int p = 0, k = 0; p < kN; ++p) {
    if (f.held[static_cast<size_t>(p)]) continue;
    double v = 0;
    for (int i = 0; i < n; ++i) {
      const double c = eig.eigenvectors()(k, i);
      if (c * c > 1e-12) v += c * c * inv[i];
    }
    out[p] = std::sqrt(s2 * v);
    ++k;
  }
  return out;
}

}  // namespace

std::variant<RigSolution, Refusal> calibrate(const common::CameraModel& camera,
                                             const std::vector<View>& views, const PoseTrack& drone,
                                             const PoseTrack& platform, const Rig& nominal,
                                             const RigOptions& o) {
  if (drone.empty())
    return Refusal{"no mocap of the drone's body: record the flight with the drone's body tracked"};
  if (platform.empty()) {
    return Refusal{
        "no mocap of the platform's body: record the flight with the platform's body tracked too"};
  }
  if (views.empty())
    return Refusal{"no image with the marker detected: fly over the marker, in view of the camera"};
  // Only views whose poses can be had anywhere in the search, so that the offset cannot buy a
  // lower cost by pushing views off the tracks.
  std::vector<const View*> usable;
  const double reach_s = o.offset_search_s + 0.05;
  for (const auto& v : views) {
    bool ok = !v.object_points.empty() && v.object_points.size() == v.pixels.size();
    for (double dt = -reach_s; ok && dt <= reach_s + 1e-9; dt += 0.01) {
      const int64_t t = v.stamp_ns - std::llround((nominal.stamp_offset_s + dt) * 1e9);
      ok = drone.at(t) && platform.at(t);
    }
    if (ok) usable.push_back(&v);
  }
  if (usable.size() < o.min_views) {
    return Refusal{std::to_string(usable.size()) +
                   " image(s) with the marker detected and both bodies tracked around them (" +
                   std::to_string(views.size()) + " with the marker): at least " +
                   std::to_string(o.min_views) + " are needed; fly longer over the marker"};
  }
  RigSolution out;
  out.before = residuals(camera, usable, drone, platform, nominal);

  // The offset, searched on a grid with everything else solved at each step (on at most 200
  // views, spread over the flight), then refined with everything else.
  std::vector<const View*> sample;
  const size_t every = std::max<size_t>(1, usable.size() / 200);
  for (size_t i = 0; i < usable.size(); i += every) sample.push_back(usable[i]);
  auto search = problem(camera, sample, drone, platform, nominal, false);
  search.held[kOffset] = true;
  Params best = Params::Zero();
  double best_cost = std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>(std::lround(o.offset_search_s / o.offset_step_s));
  for (int s = -steps; s <= steps; ++s) {
    search.held_values = Params::Zero();
    search.held_values[kOffset] = 1e3 * s * o.offset_step_s;
    const Params x = solve(search, search.held_values);
    const double cost = search.residual(x).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best = x;
    }
  }
  auto full = problem(camera, usable, drone, platform, nominal, o.intrinsics);
  Params x = solve(full, best);
  // A view fitting far worse than the others is a wrong detection: dropped, once.
  const auto errors = view_errors(full, x);
  const double limit = std::max(1.0, 3 * common::median(errors));
  std::vector<const View*> kept;
  for (size_t i = 0; i < usable.size(); ++i) {
    if (errors[i] <= limit) kept.push_back(usable[i]);
  }
  if (kept.size() < usable.size() && kept.size() >= o.min_views) {
    full = problem(camera, kept, drone, platform, nominal, o.intrinsics);
    x = solve(full, x);
    usable = kept;
  }
  out.views_used = usable.size();
  out.views_dropped = views.size() - usable.size();
  out.rig = rig_of(nominal, x);
  out.camera = camera_of(camera, x);
  out.after = residuals(out.camera, usable, drone, platform, out.rig);
  const Params s = sigmas(full, x);
  for (int i = 0; i < kN; ++i) {
    const bool angle = i < 3 || i == 7, pixels = i >= kIntrinsics && i < kIntrinsics + 4;
    const double scale = i >= kIntrinsics + 4 ? 0.01 : (pixels ? 1.0 : 1e-3);
    out.sigma[static_cast<size_t>(i)] = angle ? 1e-3 * s[i] / common::kRadPerDeg : scale * s[i];
  }

  if (out.after.reprojection_px > o.max_rms_px) {
    return Refusal{"no one rig explains these views: the corners are " +
                   std::to_string(out.after.reprojection_px) +
                   " px RMS from where the best one puts them (a camera calibration that is not "
                   "this camera's, or a "
                   "rigid body that slipped during the flight?)"};
  }
  // What the flight left undetermined, each with the motion that settles it.
  const auto& sg = out.sigma;
  std::string missing;
  // Each with its spread, against the most it may be.
  auto need = [&](double sigma, double limit, const char* unit, const std::string& what) {
    if (sigma <= limit) return;
    const std::string spread =
        std::isfinite(sigma) ? fmt::format("{:.3g} {}", sigma, unit) : "unbounded";
    missing += fmt::format("{}{} (one standard deviation {}, at most {:.3g} {} taken)",
                           missing.empty() ? "" : "; ", what, spread, limit, unit);
  };
  need(std::max(sg[0], sg[1]), o.max_sigma_deg, "deg",
       "the camera's tilt: hover at more than one height, or turn the drone over the marker");
  need(std::max(sg[2], sg[7]), o.max_sigma_deg, "deg",
       "the camera's turn about the body's z from the marker's in the platform: fly sideways over "
       "the marker, so "
       "that it is seen away from the image's centre");
  need(std::max({sg[3], sg[4], sg[8], sg[9]}), o.max_sigma_m, "m",
       "the camera's offset in the body from the marker's in the platform: turn the drone (yaw) "
       "over the marker");
  need(sg[5], o.max_sigma_m, "m", "the camera's height in the body: hover at more than one height");
  need(std::max(sg[kIntrinsics], sg[kIntrinsics + 1]), o.max_sigma_focal_px, "px",
       "the focal length: hover at more than one height over the marker");
  need(std::max(sg[kIntrinsics + 2], sg[kIntrinsics + 3]), o.max_sigma_centre_px, "px",
       "the principal point: fly sideways over the marker, so that it is seen across the image");
  // The distortion by what its spread moves the image's corner (k1 r^2 of the corner's radius
  // r, times the focal length and r).
  const double r = std::hypot(camera.width / 2.0 / camera.fx, camera.height / 2.0 / camera.fy);
  need(camera.fx * r * sg[kIntrinsics + 4] * r * r, o.max_sigma_corner_px,
       "px at the image's corner",
       "the distortion: fly sideways over the marker, so that it is seen out towards the image's "
       "edges");
  need(sg[kOffset], o.max_sigma_s, "s",
       "the stamp offset: move while the marker is in view (climb, descend or sidestep over it)");
  if (!missing.empty()) return Refusal{"this flight does not determine " + missing};
  return out;
}

}  // namespace alight::ground_station::rig
