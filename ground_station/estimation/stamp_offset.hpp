#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <optional>

// The time offset between the images and the mocap poses they are paired with, estimated
// online from the same residual as `calibrate-rig`'s: the marker where the camera puts it
// (PnP, from the drone's pose) minus where the platform's mocap body is. An image that shows
// the instant delta before its poses' puts the marker off by delta times the speed at which
// that point moves with the drone (its velocity, and its turn about the point) relative to the
// platform. A slow least-squares fit of the residual on that speed, with an intercept per axis
// (the mount's and the marker's fixed offsets), forgets samples older than its time constant.
// Pure: samples in, an estimate out.
namespace alight::ground_station::estimation {

struct StampOffsetParams {
  double time_constant_s = 30;  // the fit's memory
  // Shown once it is this certain (one standard deviation), from at least min_samples.
  double settled_sigma_s = 0.002;
  int min_samples = 120;
  // Warned of when a settled estimate is this far from zero (the pairing is off: calibrate
  // again), or has moved this far from where it first settled (it drifts).
  double warn_offset_s = 0.010;
  double warn_drift_s = 0.005;
  // Speeds are differenced over at least this long: a shorter span takes the mocap's noise
  // for motion.
  double difference_s = 0.04;
};

struct StampOffset {
  double offset_s = 0;  // the instant of the poses sent with an image minus the instant it shows
  double sigma_s = 0;
  int samples = 0;
};

// One image's poses, and the marker where its camera put it, all in the mocap world.
struct PairedImage {
  int64_t stamp_ns = 0;
  Eigen::Vector3d p_drone = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_drone = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_drone = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_platform = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_marker = Eigen::Vector3d::Zero();
};

class StampOffsetEstimator {
 public:
  enum class Warning { kNone, kOff, kDrifting };

  explicit StampOffsetEstimator(StampOffsetParams p = {}) : p_(p) {}

  // The next image (stamps increasing); what to warn of, once each time it begins.
  Warning update(const PairedImage& image);
  // The fit's residual r against its regressor j: one sample, at t_ns.
  void add(int64_t t_ns, const Eigen::Vector3d& r, const Eigen::Vector3d& j);

  // The estimate, once settled.
  std::optional<StampOffset> settled() const;
  // The fit as it stands, settled or not (none before two samples of motion).
  std::optional<StampOffset> current() const;
  // Where it first settled.
  std::optional<double> first_settled_s() const { return first_; }
  const StampOffsetParams& params() const { return p_; }

 private:
  StampOffsetParams p_;
  std::deque<PairedImage> recent_;  // for the speeds
  int64_t last_ns_ = 0;
  // Sums weighted by exp(-age / time constant): of 1, j, r, j.j, j.r and r.r.
  double w_ = 0, jj_ = 0, jr_ = 0, rr_ = 0;
  Eigen::Vector3d j_ = Eigen::Vector3d::Zero(), r_ = Eigen::Vector3d::Zero();
  int samples_ = 0;
  std::optional<double> first_;
  Warning warned_ = Warning::kNone;
};

}  // namespace alight::ground_station::estimation
